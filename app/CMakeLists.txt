# app/: executables and platform glue: the command line, the studio's GLFW window and EGL headless target.
find_package(PkgConfig REQUIRED)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
add_executable(phstudio main.cpp cli.cpp studio_main.cpp bridge_main.cpp bridge_console.cpp udp.cpp video_encoder.cpp)
target_link_libraries(phstudio PRIVATE phcore phui PkgConfig::GLFW OpenGL::EGL)
target_compile_definitions(phstudio PRIVATE PHSTUDIO_ASSET_DIR="${PROJECT_SOURCE_DIR}/assets")
