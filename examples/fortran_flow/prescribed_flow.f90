! The worked example of examples/prescribed_flow (a "CFD code" whose flow is
! prescribed: air rising uniformly through the box of its case.toml), in
! Fortran 2003 through the module of include/winnow/winnow.f90. Same mesh,
! same flow, same report lines as the C program, so that the two can be run
! against the same server case and compared (tests/test_link.cpp does).
!
!   build/apps/winnow dem serve examples/prescribed_flow/case.toml --address-file /tmp/winnow.addr &
!   build/examples/prescribed_flow_fortran "$(cat /tmp/winnow.addr)" --steps 100
!
! Options: --steps N (default 100), --velocity U (interstitial, m/s, default 0.5).
program prescribed_flow_fortran
  use, intrinsic :: iso_c_binding
  use winnow
  implicit none

  integer, parameter :: nx = 4, ny = 4, nz = 12, n = nx * ny * nz
  real(c_double), parameter :: box(3) = [0.0176d0, 0.0176d0, 0.06d0]  ! m, as case.toml's walls
  real(c_double), parameter :: air_density = 1.2d0, air_viscosity = 1.8d-5, gravity = -9.81d0
  real(c_double), parameter :: time_step = 2d-4  ! s, the CFD step

  real(c_double), target :: centres(3, n), volumes(n)
  real(c_double), target :: velocity(3, n), velocity_gradient(9, n), pressure_gradient(3, n)
  real(c_double), target :: void_fraction(n), source(3, n), drag_coefficient(n), particle_velocity(3, n)
  type(winnow_options), target :: options
  type(winnow_fields) :: fields
  type(winnow_results) :: results
  type(c_ptr) :: client
  character(len=:), allocatable :: address
  character(kind=c_char), target :: name(40)
  integer(c_int) :: rc
  integer(c_int64_t) :: k, steps
  real(c_double) :: u

  call read_arguments(address, steps, u)
  call make_mesh()
  velocity = 0
  velocity(3, :) = u
  velocity_gradient = 0
  pressure_gradient = 0
  pressure_gradient(3, :) = air_density * gravity  ! hydrostatic air, dP/dz = rho g

  call winnow_options_init(options)
  call to_c_chars("prescribed_flow Fortran example", name)
  options%client_name = c_loc(name)
  options%timeout_seconds = 120
  rc = winnow_connect(winnow_c_string(address), options, client)
  ! A main program's allocatables are never freed at its end (they are
  ! saved): freed here, as a leak checker expects.
  deallocate(address)
  if (rc /= WINNOW_OK) call fail("connect", rc)
  rc = winnow_send_mesh(client, 0_c_int64_t, int(n, c_int64_t), centres, volumes, time_step, 0d0, void_fraction)
  if (rc /= WINNOW_OK) call fail("mesh", rc)

  ! The arrays are named once; every step sends and fills the same ones.
  call winnow_fields_init(fields)
  fields%density = air_density
  fields%viscosity = air_viscosity
  fields%time_step = time_step
  fields%velocity = c_loc(velocity)
  fields%velocity_gradient = c_loc(velocity_gradient)
  fields%pressure_gradient = c_loc(pressure_gradient)
  call winnow_results_init(results)
  results%void_fraction = c_loc(void_fraction)
  results%source = c_loc(source)
  results%drag_coefficient = c_loc(drag_coefficient)
  results%particle_velocity = c_loc(particle_velocity)

  source = 0
  call report(0_c_int64_t, 0d0)
  do k = 1, steps
    rc = winnow_exchange_fields(client, k, fields, results)
    if (rc /= WINNOW_OK) call fail("exchange", rc)
    if (mod(k, 10_c_int64_t) == 0 .or. k == steps) call report(k, winnow_server_time(client))
  end do
  rc = winnow_close(client)
  if (rc /= WINNOW_OK) then
    write (0, '(a)') "prescribed_flow_fortran: closing the link failed (" // &
        winnow_f_string(winnow_status_name(rc)) // ")"
    stop 1
  end if

contains

  subroutine read_arguments(address, steps, u)
    character(len=:), allocatable, intent(out) :: address
    integer(c_int64_t), intent(out) :: steps
    real(c_double), intent(out) :: u
    character(len=256) :: arg, value
    integer :: a, status
    steps = 100
    u = 0.5d0
    if (command_argument_count() < 1) then
      write (0, '(a)') "usage: prescribed_flow_fortran ADDRESS [--steps N] [--velocity U]"
      stop 2
    end if
    call get_command_argument(1, arg)
    address = trim(arg)
    do a = 2, command_argument_count() - 1, 2
      call get_command_argument(a, arg)
      call get_command_argument(a + 1, value)
      select case (trim(arg))
      case ("--steps")
        read (value, *, iostat=status) steps
      case ("--velocity")
        read (value, *, iostat=status) u
      case default
        status = 1
      end select
      if (status /= 0) then
        write (0, '(a)') "prescribed_flow_fortran: bad option " // trim(arg) // " " // trim(value)
        stop 2
      end if
    end do
  end subroutine read_arguments

  ! A C string in an array of characters (which C_LOC may point to).
  subroutine to_c_chars(s, chars)
    character(len=*), intent(in) :: s
    character(kind=c_char), intent(out) :: chars(:)
    integer :: i
    chars = c_null_char
    do i = 1, min(len_trim(s), size(chars) - 1)
      chars(i) = s(i:i)
    end do
  end subroutine to_c_chars

  ! nx x ny x nz cells over the case's box, x fastest (as the C example).
  subroutine make_mesh()
    real(c_double) :: h(3)
    integer :: i, j, kk, c
    h = box / [nx, ny, nz]
    c = 0
    do kk = 0, nz - 1
      do j = 0, ny - 1
        do i = 0, nx - 1
          c = c + 1
          centres(:, c) = ([i, j, kk] + 0.5d0) * h
          volumes(c) = product(h)
        end do
      end do
    end do
  end subroutine make_mesh

  ! The C example's line: the server's particle count and kinetic energy,
  ! the upward force of the gas on the bed (source is the force on the gas)
  ! and the solid volume the cells hold.
  subroutine report(step, time)
    integer(c_int64_t), intent(in) :: step
    real(c_double), intent(in) :: time
    real(c_double) :: summary(WINNOW_DEM_SUMMARY_VALUES), force, solid
    summary = 0
    rc = winnow_dem_summary(client, summary)  ! zeros if the server sent none
    force = 0 - sum(source(3, :) * volumes)  ! 0 - 0 is +0, as the C example prints
    solid = sum((1 - void_fraction) * volumes)
    write (*, '(a, i4, a, f6.4, a, i0, a, es10.3, a, es13.6, a, es16.9, a)') "step ", step, "  t = ", time, &
        " s  ", nint(summary(WINNOW_SUMMARY_PARTICLES)), " particles  KE ", summary(WINNOW_SUMMARY_KINETIC_ENERGY), &
        " J  gas force on the bed ", force, " N  solid volume in the cells ", solid, " m^3"
  end subroutine report

  subroutine fail(what, rc)
    character(len=*), intent(in) :: what
    integer(c_int), intent(in) :: rc
    integer(c_int) :: ignored
    write (0, '(a)') "prescribed_flow_fortran: " // what // " failed (" // winnow_f_string(winnow_status_name(rc)) // &
        "): " // winnow_f_string(winnow_last_error(client))
    ignored = winnow_close(client)
    stop 1
  end subroutine fail

end program prescribed_flow_fortran
