# libFuzzer targets (OFFDYN_FUZZ=ON with clang; scripts/fuzz.sh): the scene
# loader and validator, the expression parser, and the RAO and table readers.
foreach(t scene expression tables)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE offdyn_builtin)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
