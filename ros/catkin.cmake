# ros/ as a catkin package of its own (a catkin workspace with this folder, or a link to it, in
# src/): trussseg_node against an installed trussseg (`cmake --install build --component dev`, its
# prefix on CMAKE_PREFIX_PATH), with catkin's roscpp. The bag tool needs the simulator, which is not
# installed: it is built by the project's own build only. The learned methods need
# $TRUSSSEG_LEARN_PLUGIN naming the plugin (the installed CLI's, next to it in bin/).
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(catkin REQUIRED COMPONENTS roscpp roslib sensor_msgs visualization_msgs)
find_package(trussseg 0.1 CONFIG REQUIRED)
catkin_package()
add_executable(trussseg_node trussseg_node.cpp cloud_conversion.cpp face_markers.cpp)
target_include_directories(trussseg_node PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(trussseg_node SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
target_compile_definitions(trussseg_node PRIVATE ROS_PACKAGE_NAME="trussseg")
target_link_libraries(trussseg_node PRIVATE trussseg::method trussseg::io ${catkin_LIBRARIES})
install(TARGETS trussseg_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
