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

# corimp_pytest(<name> [args...]): test/<name>.py run with Debian's python, given the tool directory; exit 77 skips.
function(corimp_pytest name)
  add_test(NAME ${name} COMMAND ${CORIMP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.py
           --bin ${CMAKE_BINARY_DIR}/bin --work ${CMAKE_CURRENT_BINARY_DIR}/${name}_work ${ARGN})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1" SKIP_RETURN_CODE 77)
endfunction()

# corimp_test_tool(<name> <libraries...>): test/<name>.cpp built into bin/ beside the tools, for a python check to run.
function(corimp_test_tool name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endfunction()

# corimp_rostest_executable(<name> <targets...>): test/ros/<name>.cpp, built by `make tests` after the nodes and tools
# its .test file starts, for a .test that takes launch args (which add_rostest_gtest cannot pass).
function(corimp_rostest_executable name)
  add_executable(${name} EXCLUDE_FROM_ALL ros/${name}.cpp)
  target_link_libraries(${name} corimp_ros GTest::gtest)
  add_dependencies(tests ${name})
  add_dependencies(${name} ${ARGN})
endfunction()

# corimp_rostest(<file.test> ARGS <launch args...> DEPENDENCIES <targets...> [PROPERTIES <ctest properties...>]):
# add_rostest, then the properties on the ctest test it made, whose name it derives from the file and its ARGS as
# rostest-extras.cmake does: _ctest_<project>_rostest_<file stem>__<arg with := as _>...<ext>, every '/' as '_'.
function(corimp_rostest file)
  cmake_parse_arguments(_rostest "" "" "ARGS;DEPENDENCIES;PROPERTIES" ${ARGN})
  add_rostest(${file} ARGS ${_rostest_ARGS} DEPENDENCIES ${_rostest_DEPENDENCIES})
  get_filename_component(_name ${file} NAME_WE)
  get_filename_component(_extension ${file} EXT)
  foreach(_arg ${_rostest_ARGS})
    string(REPLACE ":=" "_" _arg "${_arg}")
    string(APPEND _name "__${_arg}")
  endforeach()
  string(REPLACE "/" "_" _name "${_name}${_extension}")
  if(_rostest_PROPERTIES)
    set_tests_properties(_ctest_${PROJECT_NAME}_rostest_${_name} PROPERTIES ${_rostest_PROPERTIES})
  endif()
endfunction()

# corimp_emptied_dir_fixture(<fixture> <dir>): a ctest fixture (test ros_<fixture>) that removes <dir>, so no earlier
# run's files are there when the tests requiring <fixture> start.
function(corimp_emptied_dir_fixture fixture dir)
  add_test(NAME ros_${fixture} COMMAND ${CMAKE_COMMAND} -E remove_directory ${dir})
  set_tests_properties(ros_${fixture} PROPERTIES FIXTURES_SETUP ${fixture})
endfunction()

# ---- data / missing / metrics / simple imputers ----
corimp_gtest(test_hdf5_dataset     corimp_core)
corimp_gtest(test_read_watchdog    corimp_core)
corimp_gtest(test_missing          corimp_core)
corimp_gtest(test_metrics          corimp_core)
corimp_gtest(test_simple_imputers  corimp_core)
corimp_gtest(test_imputer_units_and_time corimp_core)
corimp_gtest(test_context_corimp_imputer  corimp_core)
# the house style: every C++ file passes .clang-format
add_test(NAME check_format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_format.sh)
# the python checks' verdicts survive python -O: no bare assert in test/'s python
add_test(NAME check_no_bare_assert COMMAND ${CORIMP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_no_bare_assert.py)
set_tests_properties(check_no_bare_assert PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
# every launch/*.launch and test/ros/*.test is XML roslaunch can read (a '--' in a comment is not)
add_test(NAME check_launch_xml COMMAND ${CORIMP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_launch_xml.py)
set_tests_properties(check_launch_xml PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
corimp_pytest(check_h5py_roundtrip)
corimp_pytest(check_tools_errors)
corimp_pytest(check_readme_promises)  # Ctrl-C, sigma, action_std, --missing-as, thread counts: as the README says
corimp_pytest(check_minari)  # Minari both ways, against a transcription of Minari 0.5's reader

# ---- stream (ROS-free: the converter's stages, staleness, masks, the live repair tick) ----
corimp_gtest(test_stream       corimp_core)
corimp_gtest(test_live_repair  corimp_core)
corimp_gtest(test_state_context_repair  corimp_core)  # context_mode causal / delayed: pairing rows with s_{t+1}
corimp_gtest(test_step_assembler  corimp_core)  # when the live repair ticks, on a fake clock: storms, copies, clock jumps
corimp_gtest(test_live_model_check  corimp_core)  # which models the live node refuses at start, and why
corimp_gtest(test_live_repair_config  corimp_core)  # imputer_node's params without a master; its context row
corimp_gtest(test_group_command  corimp_core)  # Float64MultiArray group commands in joint order, bad ones refused
corimp_gtest(test_fault_campaign_report  corimp_core)  # the live fault campaign's plan and scoring

# ---- nn / corimp ----
corimp_gtest(test_sgemm            corimp_core)
corimp_gtest(test_nn_layers        corimp_core)
corimp_gtest(test_corimp_imputer   corimp_core)
corimp_gtest(test_imputer_training corimp_core)
# nn_torch_step: the C++ side of check_nn_torch.py (Adam and training steps compared with PyTorch).
corimp_test_tool(nn_torch_step corimp_core)
corimp_pytest(check_nn_torch)
corimp_gtest(test_corimp_paper_settings corimp_core)  # the paper's defaults; no untrained net on NaN losses
# corimp_torch_fit: the C++ side of check_corimp_torch.py (CORIMP's training loop replayed in PyTorch).
corimp_test_tool(corimp_torch_fit corimp_core)
corimp_pytest(check_corimp_torch)

# ---- mice / knn ----
corimp_gtest(test_bayesian_ridge   corimp_core)
corimp_gtest(test_mice_imputer     corimp_core)
corimp_gtest(test_knn_imputer      corimp_core)
corimp_gtest(test_imputer_rows     corimp_core)  # every method's imputeRow: batch values, no allocation
corimp_gtest(test_imputer_uncertainty  corimp_core)  # corimp_ctx's sigma, partial rows, any mask
# imputer_check_runner: fits/imputes arrays written by check_mice_knn_sklearn.py (scikit-learn side).
corimp_test_tool(imputer_check_runner corimp_core CLI11::CLI11)
corimp_pytest(check_mice_knn_sklearn)
corimp_pytest(check_knn_nan_donors)  # where KNN (scikit-learn 1.6 rule) and the installed 1.2 differ

# ---- sim ----
corimp_gtest(test_mujoco_env   corimp_sim)
corimp_gtest(test_state_layout corimp_sim)  # one observation layout: sim, converter, node and model files
corimp_gtest(test_d4rl_score   corimp_sim)
corimp_gtest(test_gym_golden   corimp_sim)  # MujocoEnv against rollouts of Gym's own XML (test/data/gym_golden)
# gym_golden_rollout: raw MuJoCo + Gym's rules, writes those rollouts (not a test: see the README there).
corimp_test_tool(gym_golden_rollout mujoco::mujoco)

# ---- rl / sac ----
corimp_gtest(test_rl_infrastructure  corimp_core)
corimp_gtest(test_sac                corimp_core)
# sac_torch_step: the C++ side of check_sac_torch.py (one SAC update compared with PyTorch).
corimp_test_tool(sac_torch_step corimp_core)
corimp_pytest(check_sac_torch)
corimp_pytest(check_make_dataset)  # train_agent, make_dataset, evaluate_policy, dataset_info end to end
corimp_pytest(check_pick_policies)  # scripts/pick_policies.py --keep-expert on a fake run of the committed policies

# ---- rl / offline ----
# rl_torch_step: the C++ side of check_rl_torch.py (TD3+BC and IQL updates compared with PyTorch).
corimp_test_tool(rl_torch_step corimp_core)
corimp_pytest(check_rl_torch)
corimp_gtest(test_offline_rl  corimp_core)
corimp_gtest(test_agent_training  corimp_sim)  # the run train_agent and train_agent_node share
corimp_pytest(check_offline_train)  # train_agent --algo td3bc|iql end to end, resume, discard, bad input
corimp_pytest(check_run_reports)  # summarize_runs.py and plot_learning_curves.py on train_agent runs
# SIGKILL of every long tool at a random moment or inside a checkpoint or dataset write, then --resume or a
# re-run: outputs whole, trainings bit-identical; and a full disk (a tmpfs it mounts) (about a minute).
corimp_pytest(check_kill9_resume)
set_tests_properties(check_kill9_resume PROPERTIES TIMEOUT 600)
# Small networks run faster on one OpenBLAS thread than on two shared with the rest of the suite.
set_tests_properties(check_rl_torch _ctest_corimp_gtest_test_offline_rl check_offline_train check_run_reports
                     PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;OPENBLAS_NUM_THREADS=1")

# ---- ros live ----
corimp_gtest(test_param_reader corimp_ros)  # a param tree in memory read as the server's: no master needed
find_package(rostest REQUIRED)
# Node tests under rostest (it starts its own master); Debian's catkin adds no gtest_main, so each has a main().
add_rostest_gtest(test_imputer_node ros/imputer_node.test ros/test_imputer_node.cpp)
target_link_libraries(test_imputer_node corimp_ros GTest::gtest)
add_rostest_gtest(test_group_command_node ros/group_command.test ros/test_group_command_node.cpp)
target_link_libraries(test_group_command_node corimp_ros GTest::gtest)
add_rostest_gtest(test_bad_params ros/bad_params.test ros/test_bad_params.cpp)
target_link_libraries(test_bad_params corimp_ros GTest::gtest)
target_compile_definitions(test_bad_params PRIVATE CORIMP_IMPUTER_NODE="$<TARGET_FILE:imputer_node>"
                           CORIMP_DROPPER_NODE="$<TARGET_FILE:channel_dropper_node>" CORIMP_SIM_NODE="$<TARGET_FILE:sim_node>"
                           CORIMP_MONITOR_NODE="$<TARGET_FILE:repair_monitor>"
                           CORIMP_TRAIN_IMPUTER_NODE="$<TARGET_FILE:train_imputer_node>"
                           CORIMP_EXPERIMENT_NODE="$<TARGET_FILE:experiment_node>"
                           CORIMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_bad_params imputer_node channel_dropper_node sim_node repair_monitor train_imputer_node
                 experiment_node)
# sim_demo.test needs the model as a launch arg, which add_rostest_gtest cannot pass: the same steps by hand.
# The model comes from the offline tools (scripts/make_demo_model.sh) in a ctest fixture that runs first.
corimp_rostest_executable(test_sim_demo sim_node channel_dropper_node imputer_node gait_dataset make_dataset
                          corrupt_dataset impute_dataset)
# The sim demos and the fault campaign run alone (RUN_SERIAL): their scorers pair messages by arrival time, and
# under ctest -j2 another test could delay one process of the chain by a whole step. Tests whose verdict rests on
# the machine keeping time carry LABELS wall_clock: scripts/test.sh gives a failed one a second run.
set(CORIMP_GAIT_MODEL_DIR ${CMAKE_CURRENT_BINARY_DIR}/sim_demo_model)
corimp_rostest(ros/sim_demo.test ARGS model_file:=${CORIMP_GAIT_MODEL_DIR}/gait_corimp.h5 DEPENDENCIES test_sim_demo
               PROPERTIES FIXTURES_REQUIRED gait_model RUN_SERIAL TRUE LABELS wall_clock)
add_test(NAME ros_sim_demo_model COMMAND ${PROJECT_SOURCE_DIR}/scripts/make_demo_model.sh ${CMAKE_BINARY_DIR}/bin
         ${CORIMP_GAIT_MODEL_DIR} scripted --hidden 64 --patience 10 --max-epochs 150)
set_tests_properties(ros_sim_demo_model PROPERTIES FIXTURES_SETUP gait_model ENVIRONMENT "DEMO_STEPS=10000")
# The chain with a SAC policy and corimp_ctx fed from joint_states: the state must reach imputer_node before
# the commands it explains (one step stale, corimp_ctx does worse than zero-fill). add_rostest names a test (and
# a file) after all its args, so they are kept short: the policy by its name in policies/.
set(CORIMP_DEMO_POLICY ${PROJECT_SOURCE_DIR}/policies/halfcheetah-expert.h5)
set(CORIMP_CTX_MODEL ${CMAKE_CURRENT_BINARY_DIR}/sim_demo_ctx_model/halfcheetah-expert_corimp_ctx.h5)
corimp_rostest(ros/sim_demo.test ARGS model_file:=${CORIMP_CTX_MODEL} policy_file:=halfcheetah-expert.h5
               context_topic:=joint_states DEPENDENCIES test_sim_demo
               PROPERTIES FIXTURES_REQUIRED ctx_model RUN_SERIAL TRUE LABELS wall_clock)
add_test(NAME ros_sim_demo_ctx_model COMMAND ${PROJECT_SOURCE_DIR}/scripts/make_demo_model.sh ${CMAKE_BINARY_DIR}/bin
         ${CMAKE_CURRENT_BINARY_DIR}/sim_demo_ctx_model ${CORIMP_DEMO_POLICY} --patience 15 --max-epochs 150)
set_tests_properties(ros_sim_demo_ctx_model PROPERTIES FIXTURES_SETUP ctx_model
                     ENVIRONMENT "DEMO_STEPS=20000;DEMO_METHOD=corimp_ctx")
# The same chain in context_mode delayed: corimp_ctx fitted on the transition (s, s') of the same rollouts, each row
# published when sim_node's next joint_states arrives.
set(CORIMP_CTX_TRANSITION_MODEL ${CMAKE_CURRENT_BINARY_DIR}/sim_demo_tr/halfcheetah-expert_corimp_ctx-transition.h5)
corimp_rostest(ros/sim_demo.test ARGS model_file:=${CORIMP_CTX_TRANSITION_MODEL} policy_file:=halfcheetah-expert.h5
               context_topic:=joint_states context_mode:=delayed DEPENDENCIES test_sim_demo
               PROPERTIES FIXTURES_REQUIRED ctx_transition_model RUN_SERIAL TRUE LABELS wall_clock)
add_test(NAME ros_sim_demo_ctx_transition_model COMMAND ${PROJECT_SOURCE_DIR}/scripts/make_demo_model.sh
         ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/sim_demo_tr ${CORIMP_DEMO_POLICY} --patience 15 --max-epochs 150)
set_tests_properties(ros_sim_demo_ctx_transition_model PROPERTIES FIXTURES_SETUP ctx_transition_model
                     ENVIRONMENT "DEMO_STEPS=20000;DEMO_METHOD=corimp_ctx;DEMO_CONTEXT=transition")

# ---- ros live fault campaign (the 60 s one: bench/fault_campaign.sh) ----
# fault_campaign.test: imputer_node at 1 kHz under every fault fault_driver_node injects (the test starts,
# kills and restarts it), on sim time from a looping bag, so the clock also jumps back. Model, rollout and
# bag come from the offline tools in a fixture (about 10 s); the campaign's report: fault_campaign/report.md.
corimp_rostest_executable(test_fault_campaign imputer_node fault_driver_node make_dataset corrupt_dataset
                          impute_dataset)
target_compile_definitions(test_fault_campaign PRIVATE CORIMP_FAULT_DRIVER_NODE="$<TARGET_FILE:fault_driver_node>")
set(CORIMP_FAULT_DIR ${CMAKE_CURRENT_BINARY_DIR}/fault_campaign)
add_test(NAME ros_fault_campaign_data
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/make_fault_campaign_data.sh ${CMAKE_BINARY_DIR}/bin ${CORIMP_FAULT_DIR})
set_tests_properties(ros_fault_campaign_data PROPERTIES FIXTURES_SETUP fault_campaign_data)
# rostest directly rather than add_rostest, for a short test name (rostest exits non-zero on a failure). The
# control path (node, clock, driver, scorer: about half a core) runs under SCHED_FIFO where permitted, so the
# other tests of the suite do not decide a 1 kHz node's lost steps (ros/as_realtime.sh). Twice: the commands as a
# Float64 per joint (ros_fault_campaign), and as one Float64MultiArray group command per step
# (ros_fault_campaign_array, report-array.md), about 20 s each.
foreach(_corimp_input float64 float64_multi_array)
  if(_corimp_input STREQUAL float64)
    set(_corimp_suffix "")
  else()
    set(_corimp_suffix _array)
  endif()
  string(REPLACE _ - _corimp_report report${_corimp_suffix})
  add_test(NAME ros_fault_campaign${_corimp_suffix}
           COMMAND ${CATKIN_ENV} ${CORIMP_PYTHON} /usr/bin/rostest --package=corimp
                   --results-filename fault_campaign${_corimp_suffix}.xml --results-base-dir ${CATKIN_TEST_RESULTS_DIR}
                   ${CMAKE_CURRENT_SOURCE_DIR}/ros/fault_campaign.test
                   model_file:=${CORIMP_FAULT_DIR}/halfcheetah-expert_corimp_ctx.h5
                   dataset:=${CORIMP_FAULT_DIR}/campaign-rollout.hdf5 sim_time:=true
                   clock_bag:=${CORIMP_FAULT_DIR}/clock.bag report:=${CORIMP_FAULT_DIR}/${_corimp_report}
                   input_type:=${_corimp_input} rt_prefix:=${CMAKE_CURRENT_SOURCE_DIR}/ros/as_realtime.sh)
  set_tests_properties(ros_fault_campaign${_corimp_suffix} PROPERTIES FIXTURES_REQUIRED fault_campaign_data
                       TIMEOUT 120 RUN_SERIAL TRUE LABELS wall_clock)
endforeach()

# ---- ros real robot replay ----
# real_replay.test: a Franka Panda bag of ../shared/data/real (beside the project, as in CI) played at its own
# rate through launch/real_replay.launch, in both context modes with corimp_seq (its ridge map) — causal fitted with --time-view
# past (the node's window of recent rows), delayed with --time-view next_step (each row held back for the step
# after it) — each fitted on the other four Franka bags in a fixture (scripts/make_real_model.sh: bag_to_hdf5,
# corrupt_dataset, impute_dataset; a few seconds). About 20 s each (the bag is 13.4 s); RUN_SERIAL, since a step
# the chain falls behind on is a lost one. max_rmse: the regression bound on the dropped channels' repaired RMSE
# (Nm), the measured value with margin (docs/results/real/live.md).
corimp_rostest_executable(test_real_replay channel_dropper_node imputer_node bag_to_hdf5 corrupt_dataset
                          impute_dataset)
set(CORIMP_REAL_BAG ${PROJECT_SOURCE_DIR}/../shared/data/real/franka_panda_gpmpc_pih_1.bag)
set(CORIMP_REAL_DIR ${CMAKE_CURRENT_BINARY_DIR}/real_replay)
foreach(_corimp_mode causal delayed)
  if(_corimp_mode STREQUAL causal)
    set(_corimp_view past)
    set(_corimp_bound 0.24)  # measured 0.215 (0.275 and 0.129 Nm on the two joints; hold-last 0.250)
  else()
    set(_corimp_view next_step)
    set(_corimp_bound 0.2)  # measured 0.177 (0.223 and 0.114 Nm)
  endif()
  add_test(NAME ros_real_replay_model_${_corimp_mode}
           COMMAND env REAL_METHOD=corimp_seq ${PROJECT_SOURCE_DIR}/scripts/make_real_model.sh
                   ${CMAKE_BINARY_DIR}/bin ${CORIMP_REAL_DIR}/${_corimp_mode} ${CORIMP_REAL_BAG} state
                   --pattern block --dim-list 1,3 --rate 0.3 --seed 0 -- --seed 0 --time-view ${_corimp_view}
                   --sequence-model ridge)
  set_tests_properties(ros_real_replay_model_${_corimp_mode} PROPERTIES FIXTURES_SETUP real_model_${_corimp_mode})
  add_test(NAME ros_real_replay_${_corimp_mode}
           COMMAND ${CATKIN_ENV} ${CORIMP_PYTHON} /usr/bin/rostest --package=corimp
                   --results-filename real_replay_${_corimp_mode}.xml --results-base-dir ${CATKIN_TEST_RESULTS_DIR}
                   ${CMAKE_CURRENT_SOURCE_DIR}/ros/real_replay.test bag:=${CORIMP_REAL_BAG}
                   model_file:=${CORIMP_REAL_DIR}/${_corimp_mode}/model-corimp_seq-state.h5
                   context_mode:=${_corimp_mode}
                   max_rmse:=${_corimp_bound})
  set_tests_properties(ros_real_replay_${_corimp_mode} PROPERTIES FIXTURES_REQUIRED real_model_${_corimp_mode}
                       TIMEOUT 90 RUN_SERIAL TRUE LABELS wall_clock)
endforeach()
# The 6-DoF arm's bag: its driver's /joint_state names no joint, so dropper, imputer_node and monitor read the
# fields in order (joints_by_index, config/ur6dof_*.yaml). One bag, so corimp_ctx (context: the positions at the
# step, causal) is fitted on the bag it repairs: this checks the nameless chain end to end, not a held-out repair.
# Mid-bag the test stops imputer_node for 0.15 s (7 steps at 49.5 Hz; this 2-vCPU VM descheduled a node for ~0.1 s
# now and then): the node must catch up on every step it missed (real_replay.launch's queue_size).
set(CORIMP_UR6DOF_BAG ${PROJECT_SOURCE_DIR}/../shared/data/real/ur6dof_gpmpc_acc_twobag_r1.bag)
add_test(NAME ros_real_replay_model_ur6dof
         COMMAND env REAL_METHOD=corimp_ctx REAL_TRAIN_BAGS=${CORIMP_UR6DOF_BAG}
                 CONVERTER_CONFIG=${PROJECT_SOURCE_DIR}/config/converter_ur6dof.yaml
                 ${PROJECT_SOURCE_DIR}/scripts/make_real_model.sh ${CMAKE_BINARY_DIR}/bin ${CORIMP_REAL_DIR}/ur6dof
                 ${CORIMP_UR6DOF_BAG} state --pattern block --dim-list 0,1 --rate 0.5 --seed 0 -- --seed 0)
set_tests_properties(ros_real_replay_model_ur6dof PROPERTIES FIXTURES_SETUP real_model_ur6dof)
add_test(NAME ros_real_replay_ur6dof
         COMMAND ${CATKIN_ENV} ${CORIMP_PYTHON} /usr/bin/rostest --package=corimp
                 --results-filename real_replay_ur6dof.xml --results-base-dir ${CATKIN_TEST_RESULTS_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/ros/real_replay.test bag:=${CORIMP_UR6DOF_BAG}
                 model_file:=${CORIMP_REAL_DIR}/ur6dof/model-corimp_ctx-state.h5 context_mode:=causal
                 robot:=ur6dof topic:=/joint_state dim_list:=[0,1] drop_rate:=0.5 stall_seconds:=0.15
                 max_rmse:=0.3)  # offline on the same bag and mask 0.273 (hold-last 0.512, zero-fill 1.368)
set_tests_properties(ros_real_replay_ur6dof PROPERTIES FIXTURES_REQUIRED real_model_ur6dof
                     TIMEOUT 90 RUN_SERIAL TRUE LABELS wall_clock)

# ---- ros training nodes ----
# Node processes started by the test: bad params, Ctrl-C and resume.
add_rostest_gtest(test_train_nodes ros/train_nodes.test ros/test_train_nodes.cpp)
target_link_libraries(test_train_nodes corimp_ros GTest::gtest)
target_compile_definitions(test_train_nodes PRIVATE CORIMP_TRAIN_AGENT_NODE="$<TARGET_FILE:train_agent_node>"
                           CORIMP_TRAIN_IMPUTER_NODE="$<TARGET_FILE:train_imputer_node>")
add_dependencies(test_train_nodes train_agent_node train_imputer_node)
# train_launch.test runs launch/train.launch in a scratch directory (a launch arg, which add_rostest_gtest
# cannot pass), emptied first so no earlier run's dataset starts the jobs before the test listens.
corimp_rostest_executable(test_train_launch train_agent_node train_imputer_node)
set(CORIMP_TRAIN_LAUNCH_DIR ${CMAKE_CURRENT_BINARY_DIR}/train_launch)
corimp_rostest(ros/train_launch.test ARGS work:=${CORIMP_TRAIN_LAUNCH_DIR} DEPENDENCIES test_train_launch
               PROPERTIES FIXTURES_REQUIRED train_launch_scratch)
corimp_emptied_dir_fixture(train_launch_scratch ${CORIMP_TRAIN_LAUNCH_DIR})

# ---- ros bags ----
corimp_gtest(test_bag_converter  corimp_ros)
corimp_gtest(test_bag_group_command  corimp_ros)  # actions from Float64MultiArray group commands, ROS 1 and 2
corimp_pytest(check_bag_python)  # bags written by python rosbag, read back with h5py; CLI errors
# record_sim.launch (sim_node + rosbag record) -> bag_to_hdf5: each kept episode is make_dataset's, bit for bit
corimp_pytest(check_ros_dataset)
# the real robot bags beside the project (../shared/data/real, read in place): exact counts against python rosbag
corimp_pytest(check_real_bags --real ${CMAKE_CURRENT_SOURCE_DIR}/../../shared/data/real)
# ROS 2 bags without ROS 2 (../shared/data/ros2, read in place): every message of every fixture against python's
# sqlite3 and a plain reading of the MCAP records; the sqlite3/MCAP twins convert alike; zstd, lz4, split, no summary
corimp_test_tool(ros2_bag_dump corimp_core)
corimp_pytest(check_ros2_bags --ros2 ${CMAKE_CURRENT_SOURCE_DIR}/../../shared/data/ros2)
# bag_sim.test: `rosbag record` of sim_node (launch/record_sim.launch), converted and compared with the
# sim's own rollout. The bag path is a launch arg, which add_rostest_gtest cannot pass.
corimp_rostest_executable(test_bag_sim sim_node)
target_compile_definitions(test_bag_sim PRIVATE CORIMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/bag_sim)
corimp_rostest(ros/bag_sim.test ARGS bag:=${CMAKE_CURRENT_BINARY_DIR}/bag_sim/sim.bag DEPENDENCIES test_bag_sim
               PROPERTIES LABELS wall_clock)

# ---- kernel families (nn/kernels) ----
corimp_pytest(check_kernel_choice)  # --version names the kernel; CORIMP_KERNEL forces or refuses one
# The family objects define no symbol the linker could merge with another family's (kernels.h).
add_test(NAME kernel_objects_are_self_contained
         COMMAND ${CORIMP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_kernel_objects.py
                 --work ${CMAKE_CURRENT_BINARY_DIR}/check_kernel_objects_work $<TARGET_OBJECTS:corimp_kernels>)
set_tests_properties(kernel_objects_are_self_contained PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
# The same binaries on emulated CPUs without AVX-512 (Haswell) and without AVX (Nehalem): qemu-user
# has no AVX-512, so any AVX-512 instruction outside the avx512 family would be a SIGILL.
add_test(NAME check_older_cpus
         COMMAND ${CORIMP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_older_cpus.py --bin ${CMAKE_BINARY_DIR}/bin
                 --work ${CMAKE_CURRENT_BINARY_DIR}/check_older_cpus_work --test-sgemm $<TARGET_FILE:test_sgemm>)
set_tests_properties(check_older_cpus PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")

# ---- experiment ----
corimp_pytest(check_experiment_report)  # scripts/experiment_report.py on a synthetic run and a two-cell smoke run
corimp_gtest(test_experiment_plan corimp_core CLI11::CLI11)  # dims from dims_seed, shards, every setting in its command
target_include_directories(test_experiment_plan PRIVATE ${PROJECT_SOURCE_DIR}/src/tools)  # train_agent's flags
corimp_gtest(test_step_priority corimp_core)  # --background: SCHED_IDLE, nice 19, a session of its own
# A real single-node Slurm (test/slurm_cluster.py: slurmctld + slurmd, every file under the work folder, free
# ports picked at random: two such clusters run side by side, so no RUN_SERIAL). About 10 s.
corimp_pytest(check_slurm_cluster)
set_tests_properties(check_slurm_cluster PROPERTIES TIMEOUT 120)
# SlurmBackend on such a cluster, with a stand-in step runner: order, retries, max_parallel, stop, errors. ~20 s.
corimp_gtest(test_slurm_backend corimp_core)
# run_experiment on the smoke preset: table, report figures, re-run, SIGKILL + --resume, a failing cell and
# bad configs (about a minute); then the same grid through --backend slurm on a real single-node Slurm.
corimp_pytest(check_experiment_runner)
corimp_pytest(check_experiment_slurm)
set_tests_properties(check_experiment_runner check_experiment_slurm PROPERTIES TIMEOUT 600)
# experiment.launch (experiment_node) on the smoke preset, in a scratch directory emptied first: a run
# folder that holds a run is refused without resume.
corimp_rostest_executable(test_experiment_node experiment_node run_experiment)
set(CORIMP_EXPERIMENT_LAUNCH_DIR ${CMAKE_CURRENT_BINARY_DIR}/experiment_launch)
corimp_rostest(ros/experiment_node.test ARGS work:=${CORIMP_EXPERIMENT_LAUNCH_DIR} DEPENDENCIES test_experiment_node
               PROPERTIES FIXTURES_REQUIRED experiment_launch_scratch)
corimp_emptied_dir_fixture(experiment_launch_scratch ${CORIMP_EXPERIMENT_LAUNCH_DIR})

# ---- fuzzing: every parser fed real files and their mutations (the long campaign: bench/fuzz_all.sh) ----
add_executable(fuzz_parsers fuzz/fuzz_parsers.cpp fuzz/fuzz_targets.cpp fuzz/ros_params_target.cpp fuzz/rosparam_yaml.cpp)
target_link_libraries(fuzz_parsers PRIVATE corimp_ros corimp_sim CLI11::CLI11)
set_target_properties(fuzz_parsers PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
corimp_pytest(check_fuzz_corpus)
