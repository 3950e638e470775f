cmake_minimum_required(VERSION 3.0.2)
project(hybrid_sa)

find_package(catkin REQUIRED COMPONENTS
  message_generation std_msgs geometry_msgs sensor_msgs nav_msgs visualization_msgs std_srvs)

catkin_python_setup()

add_message_files(FILES
  Goal.msg GoalArray.msg GoalBelief.msg BlendWeights.msg ClearRegion.msg
  PickRequest.msg PickResult.msg Contact.msg TrialResult.msg TrialTick.msg TickTiming.msg NodeStatus.msg)
add_service_files(FILES ResetWorld.srv StartTrial.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs sensor_msgs nav_msgs
  visualization_msgs std_srvs)

# Every executable in scripts/ (a glob, so a new node cannot be forgotten; re-run cmake after adding one).
file(GLOB HYBRID_SA_SCRIPTS ${PROJECT_SOURCE_DIR}/scripts/*)
catkin_install_python(PROGRAMS ${HYBRID_SA_SCRIPTS}
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # test/rostest/<node or feature>/*.test (re-run cmake after adding one: make build does)
  file(GLOB_RECURSE HYBRID_SA_ROSTESTS RELATIVE ${PROJECT_SOURCE_DIR} FOLLOW_SYMLINKS
    ${PROJECT_SOURCE_DIR}/test/rostest/*.test)
  foreach(t ${HYBRID_SA_ROSTESTS})
    add_rostest(${t})
  endforeach()
  # The pytest unit suite (test/unit) as a catkin test as well: `catkin_make run_tests` runs it (target
  # run_tests_hybrid_sa_pytest_unit) and catkin_test_results reads its XML. It runs in the checkout itself
  # (the workspace's package is a folder of symlinks without the dotfiles, .importlinter among them) in the
  # environment of `make unit`: the interpreter catkin was configured with (make build: the venv's) first
  # on PATH, src/ on PYTHONPATH. One shell command (catkin's run_tests.py runs each COMMAND item in a shell).
  get_filename_component(HYBRID_SA_ROOT ${PROJECT_SOURCE_DIR}/CMakeLists.txt REALPATH)
  get_filename_component(HYBRID_SA_ROOT ${HYBRID_SA_ROOT} DIRECTORY)
  get_filename_component(HYBRID_SA_PYTHON_BIN ${PYTHON_EXECUTABLE} DIRECTORY)
  catkin_run_tests_target("pytest" "unit" "pytest-unit.xml"
    COMMAND "PATH=${HYBRID_SA_PYTHON_BIN}:$PATH PYTHONPATH=$PYTHONPATH:${HYBRID_SA_ROOT}/src ${PYTHON_EXECUTABLE} -m pytest ${HYBRID_SA_ROOT}/test/unit -q -p no:cacheprovider -n auto --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-unit.xml"
    WORKING_DIRECTORY ${HYBRID_SA_ROOT})
endif()
