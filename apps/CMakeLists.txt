file(GLOB STOWSIM_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(stowsim ${STOWSIM_APP_SOURCES})
target_link_libraries(stowsim PRIVATE stowsim::eval stowsim::generator stowsim::model stowsim::opencv CLI11::CLI11)
target_include_directories(stowsim PRIVATE ${PROJECT_SOURCE_DIR})
stowsim_target_options(stowsim)
stowsim_unity_torch(stowsim 5)
# `cmake --install`: the CLI in <prefix>/bin and its data in <prefix>/share/stowsim, where
# StowsimRoot() (core/share_dir.h) finds it from the installed binary.
include(GNUInstallDirs)
install(TARGETS stowsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets ${PROJECT_SOURCE_DIR}/config
                  ${PROJECT_SOURCE_DIR}/scenes
        DESTINATION ${CMAKE_INSTALL_DATADIR}/stowsim)
