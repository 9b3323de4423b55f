# Unit tests (gtest via catkin, so `catkin_make run_tests` and plain `ctest` both run them) and
# cross-checks against the reference implementations (h5py, scikit-learn, PyTorch) run by /usr/bin/python3.
find_package(GTest REQUIRED)
set(CORIMP_PYTHON /usr/bin/python3)

# corimp_gtest(<name> <libraries...>): test/<name>.cpp linked with gtest_main.
function(corimp_gtest name)
  catkin_add_gtest(${name} ${name}.cpp WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  target_link_libraries(${name} ${ARGN} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE CORIMP_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endfunction()

# corimp_pytest(<name>): test/<name>.py run with Debian's python, given the tool directory.
function(corimp_pytest name)
  add_test(NAME ${name} COMMAND ${CORIMP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.py
           --bin ${CMAKE_BINARY_DIR}/bin --work ${CMAKE_CURRENT_BINARY_DIR}/${name}_work)
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
endfunction()

# ---- data / missing / metrics / simple imputers ----
corimp_gtest(test_hdf5_dataset     corimp_core)
corimp_gtest(test_missing          corimp_core)
corimp_gtest(test_metrics          corimp_core)
corimp_gtest(test_simple_imputers  corimp_core)
corimp_pytest(check_h5py_roundtrip)
corimp_pytest(check_tools_errors)

# ---- nn / corimp ----
corimp_gtest(test_nn_layers        corimp_core)
corimp_gtest(test_corimp_imputer   corimp_core)
# nn_torch_step: the C++ side of check_nn_torch.py (Adam and training steps compared with PyTorch).
add_executable(nn_torch_step nn_torch_step.cpp)
target_link_libraries(nn_torch_step PRIVATE corimp_core)
set_target_properties(nn_torch_step PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
corimp_pytest(check_nn_torch)

# ---- mice / knn ----
corimp_gtest(test_bayesian_ridge   corimp_core)
corimp_gtest(test_mice_imputer     corimp_core)
corimp_gtest(test_knn_imputer      corimp_core)
# imputer_check_runner: fits/imputes arrays written by check_mice_knn_sklearn.py (scikit-learn side).
add_executable(imputer_check_runner imputer_check_runner.cpp)
target_link_libraries(imputer_check_runner PRIVATE corimp_core CLI11::CLI11)
set_target_properties(imputer_check_runner PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
corimp_pytest(check_mice_knn_sklearn)

# ---- sim ----
corimp_gtest(test_mujoco_env   corimp_sim)
corimp_gtest(test_d4rl_score   corimp_sim)

# ---- rl / sac ----
corimp_gtest(test_rl_infrastructure  corimp_core)
corimp_gtest(test_sac                corimp_core)
# sac_torch_step: the C++ side of check_sac_torch.py (one SAC update compared with PyTorch).
add_executable(sac_torch_step sac_torch_step.cpp)
target_link_libraries(sac_torch_step PRIVATE corimp_core)
set_target_properties(sac_torch_step PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
corimp_pytest(check_sac_torch)

# ---- rl / offline ----
# rl_torch_step: the C++ side of check_rl_torch.py (TD3+BC and IQL updates compared with PyTorch).
add_executable(rl_torch_step rl_torch_step.cpp)
target_link_libraries(rl_torch_step PRIVATE corimp_core)
set_target_properties(rl_torch_step PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
corimp_pytest(check_rl_torch)
corimp_gtest(test_offline_rl  corimp_core)
corimp_pytest(check_offline_train)  # train_agent --algo td3bc|iql end to end, resume, discard, bad input
# Small networks run faster on one OpenBLAS thread than on two shared with the rest of the suite.
set_tests_properties(check_rl_torch _ctest_corimp_gtest_test_offline_rl check_offline_train PROPERTIES ENVIRONMENT
                     "PYTHONDONTWRITEBYTECODE=1;OPENBLAS_NUM_THREADS=1")

# ---- ros bags ----
corimp_gtest(test_bag_converter  corimp_ros)
corimp_pytest(check_bag_python)  # bags written by python rosbag, read back with h5py; CLI errors
