cmake_minimum_required(VERSION 3.16)
project(corimp C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Portable flags: never -march=native. The instruction-set-specific code is the kernel families below,
# each built with its own target flags and chosen at run time (include/corimp/nn/kernel.h).
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
# GCC 12 reports false maybe-uninitialized warnings inside Eigen's vectorised kernels.
add_compile_options(-Wall -Wextra -Wno-maybe-uninitialized)

find_package(catkin REQUIRED COMPONENTS roscpp rosbag std_msgs sensor_msgs diagnostic_msgs rosgraph_msgs
             message_generation)
find_package(Eigen3 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(nanoflann REQUIRED)
find_package(yaml-cpp REQUIRED)
# ROS 2 bags without ROS 2 (src/core/bag2/): sqlite3 storage, MCAP chunks compressed with zstd or lz4
find_package(SQLite3 REQUIRED)
find_library(ZSTD_LIBRARY zstd REQUIRED)
find_library(LZ4_LIBRARY lz4 REQUIRED)
set(OpenGL_GL_PREFERENCE GLVND)  # silences CMP0072 from Debian's mujoco config
find_package(mujoco REQUIRED)
# OpenBLAS directly (not the libblas.so alternative) so cblas_sgemm is always the optimised one.
find_library(OPENBLAS_LIBRARY NAMES openblas REQUIRED)
find_path(OPENBLAS_INCLUDE_DIR cblas.h PATH_SUFFIXES openblas-pthread openblas REQUIRED)
find_package(OpenMP REQUIRED)  # threads of our own GEMM (nn/sgemm.cpp)

add_message_files(FILES RepairedEffort.msg StepOutcome.msg TrainingProgress.msg ExperimentProgress.msg)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES corimp_core corimp_sim
  CATKIN_DEPENDS roscpp rosbag std_msgs sensor_msgs diagnostic_msgs rosgraph_msgs message_runtime
)

# ---- corimp_core: Eigen + HDF5 + BLAS + yaml-cpp only (no ROS, no MuJoCo) ---------------------
# The kernel families, one object per instruction set (src/core/nn/kernels/kernels.h says why they may
# use no outside inline code). -fno-math-errno and -fno-trapping-math let sqrt and the ReLU selects
# vectorise; neither changes a result (nothing here reads errno or floating-point traps).
add_library(corimp_kernels OBJECT src/core/nn/kernels/generic.cpp src/core/nn/kernels/avx2.cpp
                                 src/core/nn/kernels/avx512.cpp)
target_include_directories(corimp_kernels PRIVATE include)
target_compile_options(corimp_kernels PRIVATE -fno-math-errno -fno-trapping-math)
set_source_files_properties(src/core/nn/kernels/avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
set_source_files_properties(src/core/nn/kernels/avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx2;-mfma")
set_target_properties(corimp_kernels PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB CORE_SOURCES CONFIGURE_DEPENDS src/core/*/*.cpp)
add_library(corimp_core ${CORE_SOURCES} $<TARGET_OBJECTS:corimp_kernels>)
target_include_directories(corimp_core PUBLIC include ${HDF5_INCLUDE_DIRS} ${OPENBLAS_INCLUDE_DIR})
target_link_libraries(corimp_core PUBLIC Eigen3::Eigen ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES}
                      ${OPENBLAS_LIBRARY} nanoflann::nanoflann nlohmann_json::nlohmann_json yaml-cpp)
target_link_libraries(corimp_core PRIVATE OpenMP::OpenMP_CXX SQLite::SQLite3 ${ZSTD_LIBRARY} ${LZ4_LIBRARY})
# OpenMP is for our own GEMM and element-wise passes (nn/); Eigen's products stay on the calling thread,
# as they do in every target built without OpenMP (nn/sgemm.cpp uses them for the thin shapes).
target_compile_definitions(corimp_core PRIVATE EIGEN_DONT_PARALLELIZE)
set_target_properties(corimp_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ---- corimp_sim: MuJoCo environments behind the rl/Env interface --------------------------------
file(GLOB SIM_SOURCES CONFIGURE_DEPENDS src/sim/*.cpp)
if(SIM_SOURCES)
  add_library(corimp_sim ${SIM_SOURCES})
  target_link_libraries(corimp_sim PUBLIC corimp_core mujoco::mujoco)
  target_compile_definitions(corimp_sim PUBLIC CORIMP_MODELS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models")
endif()

# ---- corimp_ros: ROS wrappers (channel buffers, live repair, fault injection, sim bridge, bags) ------
file(GLOB ROS_SOURCES CONFIGURE_DEPENDS src/ros/*.cpp)
if(ROS_SOURCES)
  add_library(corimp_ros ${ROS_SOURCES})
  target_include_directories(corimp_ros PUBLIC ${catkin_INCLUDE_DIRS})
  target_link_libraries(corimp_ros PUBLIC corimp_core ${catkin_LIBRARIES} yaml-cpp)
  if(TARGET corimp_sim)
    target_link_libraries(corimp_ros PUBLIC corimp_sim)
  endif()
  add_dependencies(corimp_ros ${PROJECT_NAME}_generate_messages_cpp)
  # experiment_node finds run_experiment and the scripts here
  target_compile_definitions(corimp_ros PRIVATE CORIMP_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                             CORIMP_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endif()

# ---- nodes: ~12-line mains over one corimp_ros class each (rosrun corimp <node>) --------------------
function(corimp_node name)
  add_executable(${name} src/nodes/${name}.cpp)
  target_link_libraries(${name} PRIVATE corimp_ros ${ARGN})
endfunction()

# ---- tools: thin mains over the libraries, one executable each ----------------------------------
function(corimp_tool name)
  add_executable(${name} src/tools/${name}.cpp)
  target_link_libraries(${name} PRIVATE CLI11::CLI11 ${ARGN})
  target_compile_definitions(${name} PRIVATE CORIMP_VERSION="${corimp_VERSION}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endfunction()

corimp_tool(dataset_info     corimp_core)
corimp_tool(corrupt_dataset  corimp_core)
corimp_tool(impute_dataset   corimp_core)
corimp_tool(dcor_matrix      corimp_core)
corimp_tool(dataset_convert  corimp_core)
corimp_tool(gait_dataset     corimp_sim)
# ---- ros bags ----
corimp_tool(bag_to_hdf5      corimp_ros)
# Also under devel/lib/corimp, where roslaunch looks for <node pkg="corimp" type="bag_to_hdf5">.
add_custom_command(TARGET bag_to_hdf5 POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION}
  COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:bag_to_hdf5>
          ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION}/bag_to_hdf5)
# ---- rl / sac ----
corimp_tool(train_agent      corimp_sim)
corimp_tool(evaluate_policy  corimp_sim)
corimp_tool(make_dataset     corimp_sim)
target_compile_definitions(make_dataset PRIVATE CORIMP_POLICIES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/policies")
# ---- experiment ----
corimp_tool(run_experiment   corimp_sim)
target_compile_definitions(run_experiment PRIVATE CORIMP_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# ---- nodes ----
corimp_node(imputer_node)
corimp_node(channel_dropper_node)
corimp_node(sim_node)
corimp_node(repair_monitor)
corimp_node(train_agent_node)
corimp_node(train_imputer_node)
corimp_node(experiment_node)  # its steps are run_experiment processes
corimp_node(fault_driver_node)  # the robot of the live fault campaign (test/ros/fault_campaign.test)
add_dependencies(experiment_node run_experiment)

if(CATKIN_ENABLE_TESTING)
  add_subdirectory(test)
endif()
add_subdirectory(bench)
