// libvtkIceTGL: IceT's OpenGL layer. Applications that draw through icetDrawFrame and read the
// framebuffer in their own callback (ParaView) need only icetGLInitialize and
// icetGLIsInitialized; icetGLDrawFrame, IceT 1's way of drawing with a callback that takes no
// arguments and the matrices read back from OpenGL, is refused with an error.
#include <IceTGL.h>

#include "dev_api.hpp"

#define SCRIM_ICET_ERROR(code, text) icetRaiseDiagnostic(code, ICET_DIAG_ERRORS, __FILE__, __LINE__, "%s", text)

IceTBoolean icetGLIsInitialized(void) {
  if (icetStateGetType(ICET_GL_INITIALIZED) == ICET_NULL) return ICET_FALSE;
  IceTBoolean on = ICET_FALSE;
  icetGetBooleanv(ICET_GL_INITIALIZED, &on);
  return on;
}

void icetGLInitialize(void) {
  if (icetGLIsInitialized())
    icetRaiseDiagnostic(ICET_INVALID_OPERATION, ICET_DIAG_WARNINGS, __FILE__, __LINE__, "%s",
                        "icetGLInitialize called multiple times.");
  icetStateSetBoolean(ICET_GL_INITIALIZED, ICET_TRUE);
  icetStateSetInteger(ICET_GL_READ_BUFFER, GL_BACK);
  icetStateSetPointer(ICET_GL_DRAW_FUNCTION, nullptr);
  icetStateSetInteger(ICET_GL_INFLATE_TEXTURE, 0);
  icetEnable(ICET_GL_DISPLAY);
  icetDisable(ICET_GL_DISPLAY_COLORED_BACKGROUND);
  icetDisable(ICET_GL_DISPLAY_INFLATE);
  icetEnable(ICET_GL_DISPLAY_INFLATE_WITH_HARDWARE);
}

void icetGLSetReadBuffer(GLenum mode) {
  if (!icetGLIsInitialized()) {
    SCRIM_ICET_ERROR(ICET_INVALID_OPERATION, "IceT OpenGL layer not initialized. Call icetGLInitialize.");
    return;
  }
  const bool valid = mode == GL_FRONT_LEFT || mode == GL_FRONT_RIGHT || mode == GL_BACK_LEFT || mode == GL_BACK_RIGHT ||
                     mode == GL_FRONT || mode == GL_BACK || mode == GL_LEFT || mode == GL_RIGHT ||
                     (mode >= GL_AUX0 && mode < GL_AUX0 + GL_AUX_BUFFERS);
  if (!valid) {
    SCRIM_ICET_ERROR(ICET_INVALID_ENUM, "Invalid OpenGL read buffer.");
    return;
  }
  icetStateSetInteger(ICET_GL_READ_BUFFER, static_cast<IceTInt>(mode));
}

void icetGLDrawCallback(IceTGLDrawCallbackType callback) {
  icetStateSetPointer(ICET_GL_DRAW_FUNCTION, reinterpret_cast<const void*>(callback));
}

IceTImage icetGLDrawFrame(void) {
  SCRIM_ICET_ERROR(ICET_INVALID_OPERATION,
                   "scrim: error: scrim's IceT does not implement icetGLDrawFrame; draw with icetDrawCallback and "
                   "icetDrawFrame (as ParaView does), reading the framebuffer in the callback");
  return IceTImage{nullptr};
}
