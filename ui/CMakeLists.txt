# ui/: the studio's model, panels and renderer (Dear ImGui + OpenGL 3.3 core / ES 3.0). No window system.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(OpenGL REQUIRED COMPONENTS OpenGL)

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
add_library(phui_model STATIC studio_model.cpp camera.cpp script.cpp)
target_link_libraries(phui_model PUBLIC phcore)

add_library(phui STATIC studio_ui.cpp renderer.cpp screenshot.cpp ${SHADER_HEADER})
target_include_directories(phui PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(phui PUBLIC phui_model PkgConfig::IMGUI OpenGL::OpenGL)
