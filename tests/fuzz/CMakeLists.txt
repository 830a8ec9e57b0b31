# libFuzzer targets (make fuzz; clang 14 with -fsanitize=fuzzer, address and undefined behaviour).
foreach(t command telemetry scene)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE phcore)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
