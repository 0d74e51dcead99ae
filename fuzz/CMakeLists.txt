# The reader fuzzers (WINNOW_FUZZ=ON, clang only): the case-file readers,
# the STL reader and the checkpoint reader with restore. Built and run by
# fuzz/run_reader_fuzz.sh; the wire-format fuzzer (decode_fuzz.c) is built by
# fuzz/run_fuzz.sh on its own.
foreach(target case_file stl checkpoint)
  add_executable(fuzz_${target} readers/${target}_fuzz.cpp)
  target_link_libraries(fuzz_${target} PRIVATE winnow_formats)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  winnow_target_defaults(fuzz_${target})
endforeach()
