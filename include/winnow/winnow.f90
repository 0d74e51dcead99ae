! Fortran 2003 interfaces to the Winnow C client library (winnow/client.h):
! a CFD code written in Fortran couples to the DEM server (`winnow dem serve`)
! through these, with ISO_C_BINDING and no wrapper code in C. Compile this
! file with your code and link libwinnow_client (examples/fortran_flow).
!
! Everything is the C library's own: the same calls, the same status codes,
! the same struct layouts (bind(c)), arrays per cell as the C header says
! (vectors x y z per cell, the velocity gradient row-major per cell). Strings
! going in end with c_null_char (winnow_c_string does it); strings coming
! out are C pointers (winnow_f_string turns one into a Fortran string).
!
! Unsigned C types have no Fortran kind: capabilities (uint32_t) are held in
! integer(c_int32_t), which has the same bits for the values defined here.
module winnow
  use, intrinsic :: iso_c_binding
  implicit none
  private

  public :: winnow_options, winnow_fields, winnow_results
  public :: winnow_version, winnow_options_init, winnow_connect, winnow_capabilities, winnow_send_mesh
  public :: winnow_fields_init, winnow_results_init, winnow_exchange_fields, winnow_exchange
  public :: winnow_server_time, winnow_server_ended, winnow_dem_summary, winnow_request_output
  public :: winnow_last_error, winnow_status_name, winnow_close
  public :: winnow_c_string, winnow_f_string

  ! winnow_status (client.h)
  integer(c_int), parameter, public :: WINNOW_OK = 0, WINNOW_ERR_ARGUMENT = 1, WINNOW_ERR_CONNECT = 2, &
      WINNOW_ERR_TIMEOUT = 3, WINNOW_ERR_CLOSED = 4, WINNOW_ERR_IO = 5, WINNOW_ERR_PROTOCOL = 6, &
      WINNOW_ERR_VERSION = 7, WINNOW_ERR_DATA = 8, WINNOW_ERR_AUTH = 9, WINNOW_ERR_TOO_LARGE = 10, &
      WINNOW_ERR_MEMORY = 11, WINNOW_ERR_SERVER = 12
  integer(c_int32_t), parameter, public :: WINNOW_CAP_IMPLICIT_DRAG = 1, WINNOW_CAP_DEM_SUMMARY = 2
  ! The DEM summary (winnow_dem_summary): its length and, 1-based, where each value is.
  integer, parameter, public :: WINNOW_DEM_SUMMARY_VALUES = 8
  integer, parameter, public :: WINNOW_SUMMARY_PARTICLES = 1, WINNOW_SUMMARY_KINETIC_ENERGY = 2, &
      WINNOW_SUMMARY_VELOCITY_X = 3, WINNOW_SUMMARY_MASS = 6, WINNOW_SUMMARY_SUBSTEPS = 7, &
      WINNOW_SUMMARY_DEM_SECONDS = 8

  ! struct winnow_options
  type, bind(c) :: winnow_options
    real(c_double) :: timeout_seconds
    type(c_ptr) :: token
    type(c_ptr) :: client_name
    integer(c_int32_t) :: capabilities
    integer(c_int32_t) :: part
    integer(c_int32_t) :: parts
    integer(c_int64_t) :: max_cells
  end type winnow_options

  ! struct winnow_fields: set the pointers with c_loc of TARGET arrays.
  type, bind(c) :: winnow_fields
    real(c_double) :: density
    real(c_double) :: viscosity
    real(c_double) :: time_step
    type(c_ptr) :: velocity
    type(c_ptr) :: velocity_gradient
    type(c_ptr) :: pressure_gradient
  end type winnow_fields

  ! struct winnow_results
  type, bind(c) :: winnow_results
    type(c_ptr) :: void_fraction
    type(c_ptr) :: source
    type(c_ptr) :: drag_coefficient
    type(c_ptr) :: particle_velocity
  end type winnow_results

  interface
    function winnow_version() bind(c, name="winnow_version")
      import :: c_ptr
      type(c_ptr) :: winnow_version
    end function winnow_version

    subroutine winnow_options_init(options) bind(c, name="winnow_options_init")
      import :: winnow_options
      type(winnow_options), intent(out) :: options
    end subroutine winnow_options_init

    function winnow_connect(address, options, client) bind(c, name="winnow_connect")
      import :: c_int, c_char, c_ptr, winnow_options
      character(kind=c_char), dimension(*), intent(in) :: address
      type(winnow_options), intent(in) :: options
      type(c_ptr), intent(out) :: client
      integer(c_int) :: winnow_connect
    end function winnow_connect

    function winnow_capabilities(client) bind(c, name="winnow_capabilities")
      import :: c_ptr, c_int32_t
      type(c_ptr), value :: client
      integer(c_int32_t) :: winnow_capabilities
    end function winnow_capabilities

    function winnow_send_mesh(client, step, n, centres, volumes, time_step, start_time, void_fraction) &
        bind(c, name="winnow_send_mesh")
      import :: c_ptr, c_int, c_int64_t, c_double
      type(c_ptr), value :: client
      integer(c_int64_t), value :: step, n
      real(c_double), dimension(*), intent(in) :: centres, volumes
      real(c_double), value :: time_step, start_time
      real(c_double), dimension(*), intent(out) :: void_fraction
      integer(c_int) :: winnow_send_mesh
    end function winnow_send_mesh

    subroutine winnow_fields_init(fields) bind(c, name="winnow_fields_init")
      import :: winnow_fields
      type(winnow_fields), intent(out) :: fields
    end subroutine winnow_fields_init

    subroutine winnow_results_init(results) bind(c, name="winnow_results_init")
      import :: winnow_results
      type(winnow_results), intent(out) :: results
    end subroutine winnow_results_init

    function winnow_exchange_fields(client, step, fields, results) bind(c, name="winnow_exchange_fields")
      import :: c_ptr, c_int, c_int64_t, winnow_fields, winnow_results
      type(c_ptr), value :: client
      integer(c_int64_t), value :: step
      type(winnow_fields), intent(in) :: fields
      type(winnow_results), intent(in) :: results  ! the struct is read; the arrays it names are written
      integer(c_int) :: winnow_exchange_fields
    end function winnow_exchange_fields

    ! The positional form; here every array is required (winnow_exchange_fields
    ! can leave the optional ones c_null_ptr).
    function winnow_exchange(client, step, density, viscosity, time_step, velocity, velocity_gradient, &
        pressure_gradient, void_fraction, source, drag_coefficient, particle_velocity) &
        bind(c, name="winnow_exchange")
      import :: c_ptr, c_int, c_int64_t, c_double
      type(c_ptr), value :: client
      integer(c_int64_t), value :: step
      real(c_double), value :: density, viscosity, time_step
      real(c_double), dimension(*), intent(in) :: velocity, velocity_gradient, pressure_gradient
      real(c_double), dimension(*), intent(out) :: void_fraction, source, drag_coefficient, particle_velocity
      integer(c_int) :: winnow_exchange
    end function winnow_exchange

    function winnow_server_time(client) bind(c, name="winnow_server_time")
      import :: c_ptr, c_double
      type(c_ptr), value :: client
      real(c_double) :: winnow_server_time
    end function winnow_server_time

    function winnow_server_ended(client) bind(c, name="winnow_server_ended")
      import :: c_ptr, c_int
      type(c_ptr), value :: client
      integer(c_int) :: winnow_server_ended
    end function winnow_server_ended

    function winnow_dem_summary(client, summary) bind(c, name="winnow_dem_summary")
      import :: c_ptr, c_int, c_double
      type(c_ptr), value :: client
      real(c_double), dimension(*), intent(out) :: summary
      integer(c_int) :: winnow_dem_summary
    end function winnow_dem_summary

    function winnow_request_output(client, step) bind(c, name="winnow_request_output")
      import :: c_ptr, c_int, c_int64_t
      type(c_ptr), value :: client
      integer(c_int64_t), value :: step
      integer(c_int) :: winnow_request_output
    end function winnow_request_output

    function winnow_last_error(client) bind(c, name="winnow_last_error")
      import :: c_ptr
      type(c_ptr), value :: client
      type(c_ptr) :: winnow_last_error
    end function winnow_last_error

    function winnow_status_name(status) bind(c, name="winnow_status_name")
      import :: c_ptr, c_int
      integer(c_int), value :: status
      type(c_ptr) :: winnow_status_name
    end function winnow_status_name

    function winnow_close(client) bind(c, name="winnow_close")
      import :: c_ptr, c_int
      type(c_ptr), value :: client
      integer(c_int) :: winnow_close
    end function winnow_close

    function c_strlen(s) bind(c, name="strlen")
      import :: c_ptr, c_size_t
      type(c_ptr), value :: s
      integer(c_size_t) :: c_strlen
    end function c_strlen
  end interface

contains

  ! A Fortran string as C wants it: trailing blanks dropped, NUL added.
  function winnow_c_string(s) result(c)
    character(len=*), intent(in) :: s
    character(kind=c_char, len=:), allocatable :: c
    c = trim(s) // c_null_char
  end function winnow_c_string

  ! A C string (winnow_version, winnow_last_error, winnow_status_name) as a
  ! Fortran string; "" for a null pointer.
  function winnow_f_string(p) result(s)
    type(c_ptr), intent(in) :: p
    character(len=:), allocatable :: s
    character(kind=c_char), dimension(:), pointer :: chars
    integer :: i, n
    if (.not. c_associated(p)) then
      s = ""
      return
    end if
    n = int(c_strlen(p))
    call c_f_pointer(p, chars, [n])
    allocate(character(len=n) :: s)
    do i = 1, n
      s(i:i) = chars(i)
    end do
  end function winnow_f_string

end module winnow
