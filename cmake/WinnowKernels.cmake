# One source for CPU and GPU: files that hold kernels are ordinary .cpp files.
# In the default build g++ compiles them with OpenMP; with WINNOW_CUDA=ON the
# very same files are handed to nvcc as CUDA sources.
function(winnow_kernel_sources)
  if(WINNOW_CUDA)
    set_source_files_properties(${ARGN} PROPERTIES LANGUAGE CUDA)
  endif()
endfunction()

# Compile definitions and flags every Winnow target shares.
function(winnow_target_defaults target)
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wno-unknown-pragmas>
    $<$<COMPILE_LANGUAGE:CUDA>:--extended-lambda --expt-relaxed-constexpr -Xcompiler=-fopenmp>)
endfunction()
