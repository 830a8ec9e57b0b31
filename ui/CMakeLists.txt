# ui/: the studio's model, panels and renderer (Dear ImGui + OpenGL 3.3 core / ES 3.0). No window system.
# phstudio_imgui: Dear ImGui 1.86 with its GLFW and OpenGL 3 backends, and GL.
if(EMSCRIPTEN)
  # Debian's libimgui is native: the browser build compiles the same release from Debian's source
  # package, which make web unpacks into PHSTUDIO_IMGUI_DIR (web/README.md).
  set(PHSTUDIO_IMGUI_DIR "" CACHE PATH "Dear ImGui 1.86 sources (Debian source package imgui)")
  if(NOT EXISTS ${PHSTUDIO_IMGUI_DIR}/imgui.cpp)
    message(FATAL_ERROR "PHSTUDIO_IMGUI_DIR='${PHSTUDIO_IMGUI_DIR}' holds no imgui.cpp: run make web")
  endif()
  add_library(phstudio_imgui STATIC
    ${PHSTUDIO_IMGUI_DIR}/imgui.cpp ${PHSTUDIO_IMGUI_DIR}/imgui_draw.cpp ${PHSTUDIO_IMGUI_DIR}/imgui_tables.cpp
    ${PHSTUDIO_IMGUI_DIR}/imgui_widgets.cpp ${PHSTUDIO_IMGUI_DIR}/backends/imgui_impl_glfw.cpp
    ${PHSTUDIO_IMGUI_DIR}/backends/imgui_impl_opengl3.cpp)
  target_compile_definitions(phstudio_imgui PUBLIC IMGUI_IMPL_OPENGL_ES3)  # WebGL2, GLSL ES 3.00
  target_compile_options(phstudio_imgui PRIVATE -w)
  target_include_directories(phstudio_imgui SYSTEM PUBLIC ${PHSTUDIO_IMGUI_DIR} ${PHSTUDIO_IMGUI_DIR}/backends)
  set(PHUI_SCREENSHOT screenshot.cpp)  # no PNG writer in a browser (no stb there): the page encodes the pixels
else()
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  find_package(OpenGL REQUIRED COMPONENTS OpenGL)
  add_library(phstudio_imgui INTERFACE)
  target_link_libraries(phstudio_imgui INTERFACE PkgConfig::IMGUI OpenGL::OpenGL)
  set(PHUI_SCREENSHOT screenshot.cpp)
endif()

# The shaders, embedded as string constants (shaders/README.md).
set(PHSTUDIO_SHADERS mesh.vert mesh.frag line.vert line.frag)
set(SHADER_HEADER ${PROJECT_BINARY_DIR}/generated/generated/shaders_embedded.hpp)
set(SHADER_INPUTS "")
foreach(s ${PHSTUDIO_SHADERS})
  list(APPEND SHADER_INPUTS ${PROJECT_SOURCE_DIR}/shaders/${s})
endforeach()
string(REPLACE ";" "," SHADER_NAMES "${PHSTUDIO_SHADERS}")
add_custom_command(
  OUTPUT ${SHADER_HEADER}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SHADER_HEADER} -DDIR=${PROJECT_SOURCE_DIR}/shaders -DNAMES=${SHADER_NAMES}
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${SHADER_INPUTS} ${PROJECT_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "Embedding shaders")

# The model (no ImGui, no GL): unit-testable on its own.
add_library(phui_model STATIC studio_model.cpp camera.cpp camera_json.cpp script.cpp grasp_model.cpp video.cpp)
target_link_libraries(phui_model PUBLIC phcore)

add_library(phui STATIC studio_ui.cpp video_ui.cpp bridge_ui.cpp grasp_ui.cpp plot.cpp renderer.cpp ${PHUI_SCREENSHOT} ${SHADER_HEADER})
target_include_directories(phui PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(phui PUBLIC phui_model phstudio_imgui)
