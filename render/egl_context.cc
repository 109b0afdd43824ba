#include "render/egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl3.h>

#include <cstdio>
#include <cstring>
#include <mutex>
#include <sstream>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

namespace semloc {

namespace {

std::string EglErrorName(EGLint e) {
  switch (e) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_CURRENT_SURFACE:
      return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_NATIVE_PIXMAP:
      return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW:
      return "EGL_BAD_NATIVE_WINDOW";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    case EGL_CONTEXT_LOST:
      return "EGL_CONTEXT_LOST";
    default: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "EGL error 0x%04x", static_cast<unsigned>(e));
      return buf;
    }
  }
}

// True when the space-separated extension list `list` holds `name` as a whole word.
bool HasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    const bool starts = p == list || p[-1] == ' ';
    const bool ends = p[n] == '\0' || p[n] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

// Under AddressSanitizer, runs LeakSanitizer's check once, before the process starts Mesa.
// LeakSanitizer's end-of-process check stops every thread with ptrace, and llvmpipe's
// rasteriser threads make its tracer fault now and then ("Tracer caught signal 11"), which
// fails a correct run. Checking here covers everything the process did before it asked for
// GL and turns the end-of-process check off (documented behaviour of __lsan_do_leak_check);
// leaks made after GL starts go unchecked in that process. Other builds: nothing.
void CheckLeaksBeforeMesaStarts() {
#if defined(__SANITIZE_ADDRESS__)
  static std::once_flag once;
  std::call_once(once, [] { __lsan_do_leak_check(); });
#endif
}

}  // namespace

std::string_view EglPlatformName(EglPlatform platform) {
  switch (platform) {
    case EglPlatform::kSurfacelessMesa:
      return "surfaceless";
    case EglPlatform::kDevice:
      return "device";
    case EglPlatform::kDefaultDisplay:
      return "default";
  }
  return "unknown";
}

EglContext::EglContext(const EglContextOptions& options) {
  CheckLeaksBeforeMesaStarts();
  // Client extensions (EGL 1.5 / EGL_EXT_client_extensions): queried on EGL_NO_DISPLAY.
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  const bool platform_base =
      HasExtension(client, "EGL_EXT_platform_base") && get_platform_display != nullptr;

  for (const EglPlatform platform : options.platforms) {
    switch (platform) {
      case EglPlatform::kSurfacelessMesa: {
        if (!platform_base || !HasExtension(client, "EGL_MESA_platform_surfaceless")) {
          attempts_.push_back("surfaceless: EGL_MESA_platform_surfaceless not offered");
          break;
        }
        EGLDisplay d =
            get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
        if (TryDisplay(d, "surfaceless")) {
          platform_ = platform;
          return;
        }
        break;
      }
      case EglPlatform::kDevice: {
        auto query_devices =
            reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
        if (!platform_base || !HasExtension(client, "EGL_EXT_platform_device") ||
            query_devices == nullptr) {
          attempts_.push_back("device: EGL_EXT_platform_device / eglQueryDevicesEXT not offered");
          break;
        }
        EGLDeviceEXT devices[16];
        EGLint count = 0;
        if (!query_devices(16, devices, &count) || count == 0) {
          attempts_.push_back("device: eglQueryDevicesEXT found no device (" +
                              EglErrorName(eglGetError()) + ")");
          break;
        }
        for (EGLint i = 0; i < count; ++i) {
          EGLDisplay d = get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
          if (TryDisplay(d, "device " + std::to_string(i) + " of " + std::to_string(count))) {
            platform_ = platform;
            return;
          }
        }
        break;
      }
      case EglPlatform::kDefaultDisplay: {
        if (TryDisplay(eglGetDisplay(EGL_DEFAULT_DISPLAY), "default display")) {
          platform_ = platform;
          return;
        }
        break;
      }
    }
  }
  std::ostringstream msg;
  msg << "no EGL platform gave an OpenGL ES 3.0 context (needs Mesa's libegl-mesa0 and "
         "libgl1-mesa-dri, or a GPU driver; scripts/install-deps.sh installs them). Tried:";
  if (attempts_.empty()) msg << " nothing (no platform was asked for)";
  for (const std::string& a : attempts_) msg << "\n  " << a;
  throw EglError(msg.str());
}

bool EglContext::TryDisplay(void* display, const std::string& label) {
  auto fail = [&](const std::string& what) {
    attempts_.push_back(label + ": " + what + " (" + EglErrorName(eglGetError()) + ")");
    return false;
  };
  EGLDisplay d = display;
  if (d == EGL_NO_DISPLAY) return fail("no display");
  EGLint major = 0, minor = 0;
  // Displays are never terminated: an EGLDisplay is shared by every context of the process on
  // the same platform, and eglTerminate would pull it from under the others.
  if (!eglInitialize(d, &major, &minor)) return fail("eglInitialize failed");
  if (!eglBindAPI(EGL_OPENGL_ES_API)) return fail("eglBindAPI(EGL_OPENGL_ES_API) failed");
  const char* ext = eglQueryString(d, EGL_EXTENSIONS);
  const bool surfaceless = HasExtension(ext, "EGL_KHR_surfaceless_context");

  const EGLint config_attribs[] = {EGL_SURFACE_TYPE, surfaceless ? 0 : EGL_PBUFFER_BIT,
                                   EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint configs = 0;
  if (!eglChooseConfig(d, config_attribs, &config, 1, &configs) || configs == 0) {
    if (!surfaceless || !HasExtension(ext, "EGL_KHR_no_config_context")) {
      return fail("EGL " + std::to_string(major) + "." + std::to_string(minor) +
                  ": no OpenGL ES 3 config");
    }
    config = EGL_NO_CONFIG_KHR;
  }
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0,
                                    EGL_NONE};
  EGLContext c = eglCreateContext(d, config, EGL_NO_CONTEXT, context_attribs);
  if (c == EGL_NO_CONTEXT) return fail("eglCreateContext(OpenGL ES 3.0) failed");
  EGLSurface s = EGL_NO_SURFACE;
  if (!surfaceless) {
    const EGLint pbuffer_attribs[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
    s = eglCreatePbufferSurface(d, config, pbuffer_attribs);
    if (s == EGL_NO_SURFACE) {
      eglDestroyContext(d, c);
      return fail("no EGL_KHR_surfaceless_context and eglCreatePbufferSurface failed");
    }
  }
  if (!eglMakeCurrent(d, s, s, c)) {
    const std::string why = "eglMakeCurrent failed (" + EglErrorName(eglGetError()) + ")";
    if (s != EGL_NO_SURFACE) eglDestroySurface(d, s);
    eglDestroyContext(d, c);
    attempts_.push_back(label + ": " + why);
    return false;
  }
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  gl_version_ = version ? version : "";
  gl_renderer_ = renderer ? renderer : "";
  attempts_.push_back(label + ": EGL " + std::to_string(major) + "." + std::to_string(minor) +
                      ", " + gl_version_ + ", " + gl_renderer_);
  display_ = d;
  context_ = c;
  surface_ = s;
  return true;
}

EglContext::~EglContext() {
  if (context_ == nullptr) return;
  if (eglGetCurrentContext() == context_) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  if (surface_ != nullptr) eglDestroySurface(display_, surface_);
  eglDestroyContext(display_, context_);
}

void EglContext::MakeCurrent() const {
  if (eglGetCurrentContext() == context_) return;
  if (!eglMakeCurrent(display_, surface_, surface_, context_)) {
    throw EglError("eglMakeCurrent failed on the " + std::string(PlatformName()) + " platform (" +
                   EglErrorName(eglGetError()) +
                   "); is the context current "
                   "on another thread?");
  }
}

}  // namespace semloc
