# Benchmarks: each compares against a peer measured in the same run and prints the ratio. Not tests.
function(corimp_bench name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE CLI11::CLI11 ${ARGN})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()

# ---- data ----
corimp_bench(bench_hdf5_io  corimp_core)  # runs peer_hdf5_h5py.py (h5py side) itself
target_compile_definitions(bench_hdf5_io PRIVATE CORIMP_BENCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
corimp_bench(bench_dcor     corimp_core)  # numpy's O(n^2) definition as the peer

# ---- nn / corimp ----
corimp_bench(bench_sgemm  corimp_core)  # our GEMM against cblas_sgemm, same run
corimp_bench(bench_corimp_train  corimp_core)  # runs peer_corimp_torch.py (PyTorch side) itself
target_compile_definitions(bench_corimp_train PRIVATE CORIMP_BENCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# ---- mice / knn ----
corimp_bench(bench_imputers  corimp_core)  # driven by run_imputer_bench.py (scikit-learn side)
corimp_bench(bench_imputer_rows  corimp_core)  # imputeRow per tick against impute() of one row

# ---- sim ----
corimp_bench(bench_env_steps  corimp_sim)

# ---- rl / sac ----
corimp_bench(bench_sac_update    corimp_core)  # runs peer_sac_torch.py (PyTorch side) itself
target_compile_definitions(bench_sac_update PRIVATE CORIMP_BENCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
corimp_bench(bench_make_dataset  corimp_sim)

# ---- ros bags ----
corimp_bench(bench_bag_to_hdf5  corimp_core ${catkin_LIBRARIES})  # runs bag_to_hdf5 and peer_bag_to_hdf5.py
target_include_directories(bench_bag_to_hdf5 PRIVATE ${catkin_INCLUDE_DIRS})
target_compile_definitions(bench_bag_to_hdf5 PRIVATE CORIMP_BENCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                           CORIMP_TOOL_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(bench_bag_to_hdf5 bag_to_hdf5)

# ---- rl / offline ----
corimp_bench(bench_offline_rl  corimp_core)  # runs peer_offline_rl_torch.py (PyTorch side) itself
target_compile_definitions(bench_offline_rl PRIVATE CORIMP_BENCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# ---- ros live ----
corimp_bench(bench_live_latency  corimp_ros)  # starts its own rosmaster, imputer_node and topic_tools relay
target_compile_definitions(bench_live_latency PRIVATE CORIMP_IMPUTER_NODE="$<TARGET_FILE:imputer_node>")
add_dependencies(bench_live_latency imputer_node)
