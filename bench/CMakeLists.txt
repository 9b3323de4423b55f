# Benchmarks: each compares against a peer measured in the same run and prints the ratio. Not tests.
function(corimp_bench name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE CLI11::CLI11 ${ARGN})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()

# ---- data ----

# ---- nn / corimp ----

# ---- mice / knn ----

# ---- sim ----
corimp_bench(bench_env_steps  corimp_sim)
