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
  file(GLOB HYBRID_SA_ROSTESTS RELATIVE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/test/rostest/*.test)
  foreach(t ${HYBRID_SA_ROSTESTS})
    add_rostest(${t})
  endforeach()
endif()
