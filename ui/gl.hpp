#pragma once
// OpenGL 3.3 core on the desktop (Mesa exports every entry point: no loader), OpenGL ES 3.0 in the
// browser. The renderer uses only what both have.
#ifdef __EMSCRIPTEN__
#include <GLES3/gl3.h>
#else
#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>
#endif
