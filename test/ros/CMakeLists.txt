# rostests of what crosses ROS: the whole stack, a swapped-in simulator, an external simulator of
# sizes the core does not know (sim:=external), a task of another package's library, two actors,
# bad input, a
# learner relaunched from its checkpoint and its exit status when a checkpoint cannot be kept,
# /diagnostics and the agent's dynamic_reconfigure knobs, the security and crash checks, and the
# chaos soak (nodes of train.launch killed on a seeded schedule; a few minutes).
# Headless; each has a time limit in its .test file.
find_package(rostest REQUIRED)
set(E2DC_ROSTEST_DEPS sim_node agent_node learner_node e2dc_bind_to_ros_ip
    ${PROJECT_NAME}_generate_messages_py)
foreach(t stack stack_python two_actors bad_input resume checkpoint_failure quantile_image
          plot_curves bags security hosts diagnostics reconfigure crash external_sim chaos sockets
          sockets_ros_ip scene rviz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}.test)
    add_rostest(${t}.test DEPENDENCIES ${E2DC_ROSTEST_DEPS})
  endif()
endforeach()
# The nodes on a task library's task: the downstream example's, built with the unit tests.
add_rostest(library_task.test DEPENDENCIES ${E2DC_ROSTEST_DEPS} e2dc_test_downstream_tasks)
