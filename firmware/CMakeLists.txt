# The application: configuration, design tools, loop, modes, wiring. Library code is every .cpp except the
# *_main.cpp files, which become executables.
file(GLOB_RECURSE fw_all CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
set(fw_lib_srcs)
foreach(f IN LISTS fw_all)
  if(NOT f MATCHES "_main\\.cpp$")
    list(APPEND fw_lib_srcs "${f}")
  endif()
endforeach()
add_library(rov_firmware STATIC ${fw_lib_srcs})
target_link_libraries(rov_firmware PUBLIC rov_root rov_control rov_hal rov_drivers rov_platform rov_host_sim
                      Threads::Threads)
rov_use_pch(rov_firmware)

rov_executable(rov-design SOURCES design/rov_design_main.cpp LINK rov_firmware)
rov_executable(rov-plant-demo SOURCES apps/rov_plant_demo_main.cpp LINK rov_firmware)
rov_executable(rov-can SOURCES apps/rov_can_main.cpp LINK rov_firmware)
rov_executable(rov-sim SOURCES apps/rov_sim_main.cpp LINK rov_firmware)
target_compile_definitions(rov-sim PRIVATE ROV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rov_executable(rov-scoreboard SOURCES apps/rov_scoreboard_main.cpp LINK rov_firmware)
target_compile_definitions(rov-scoreboard PRIVATE ROV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rov_executable(rov-fw SOURCES apps/rov_fw_main.cpp LINK rov_firmware)
