# One source for CPU and GPU: files that hold kernels are ordinary .cpp files.
# In the default build g++ compiles them with OpenMP; with WINNOW_CUDA=ON the
# very same files are handed to nvcc as CUDA sources.
function(winnow_kernel_sources)
  if(WINNOW_CUDA)
    set_source_files_properties(${ARGN} PROPERTIES LANGUAGE CUDA)
  endif()
endfunction()

# Compile definitions and flags every Winnow target shares. nvcc is held
# to g++'s standard: every nvcc warning is an error (a call from device code
# into a host-only function, cross-execution-space-call, is a GPU crash
# waiting to happen; an extended lambda that captures `this` hands the GPU
# a host pointer), and the host compiler it drives gets g++'s warnings.
function(winnow_target_defaults target)
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wno-unknown-pragmas>
    $<$<COMPILE_LANGUAGE:CUDA>:--extended-lambda --expt-relaxed-constexpr -Xcompiler=-fopenmp
      --Werror all-warnings -Xcudafe --display_error_number -Xcompiler=-Wall,-Wextra,-Wno-unknown-pragmas>)
  if(NOT WINNOW_CUDA_FMAD)
    target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:-fmad=false>)
  endif()
endfunction()
