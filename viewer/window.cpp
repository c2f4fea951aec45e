#include "viewer/window.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <vector>

#include <GL/glew.h>
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include "util/image_io.h"

namespace aplod {

namespace {

// Input the GLFW callbacks collect between frames (GLFW calls them without a context
// pointer we could use here: they chain to ImGui's, installed first).
struct Input {
  bool dragging = false;
  double x = 0, y = 0;
  double scroll = 0;
  std::vector<int> pressed;
};
Input input;

constexpr double kPresetSizes[] = {1024, 256, 64, 16};

// A window with a current OpenGL 3.3 core context and GLEW loaded.
Result<GLFWwindow*> openWindow(const std::string& title, int width, int height) {
  if (!glfwInit()) return Error{"cannot open a window (no display? use --screenshot FILE.png, which needs none)"};
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  GLFWwindow* window = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!window) {
    glfwTerminate();
    return Error{"cannot create an OpenGL 3.3 core window"};
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(1);
  glewExperimental = GL_TRUE;
  if (glewInit() != GLEW_OK) {
    glfwDestroyWindow(window);
    glfwTerminate();
    return Error{"GLEW cannot load OpenGL"};
  }
  glGetError();  // GLEW's probe leaves GL_INVALID_ENUM on core profiles
  return window;
}

void startOverlay(GLFWwindow* window) {
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  // Our callbacks chain to ImGui's (installed first, with install_callbacks = true).
  glfwSetScrollCallback(window, [](GLFWwindow* w, double dx, double dy) {
    ImGui_ImplGlfw_ScrollCallback(w, dx, dy);
    if (!ImGui::GetIO().WantCaptureMouse) input.scroll += dy;
  });
  glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int scancode, int action, int mods) {
    ImGui_ImplGlfw_KeyCallback(w, key, scancode, action, mods);
    if (action == GLFW_PRESS && !ImGui::GetIO().WantCaptureKeyboard) input.pressed.push_back(key);
  });
}

void stopOverlay() {
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
}

// Keys, drags and the wheel since the last frame, applied to the view.
void applyInput(GLFWwindow* window, ViewState& s) {
  for (int key : input.pressed) {
    if (key >= GLFW_KEY_0 && key <= GLFW_KEY_5) s.variant = static_cast<Variant>(key - GLFW_KEY_0);
    if (key >= GLFW_KEY_F1 && key <= GLFW_KEY_F4) s.size = kPresetSizes[key - GLFW_KEY_F1];
    if (key == GLFW_KEY_W) s.wireframe = !s.wireframe;
    if (key == GLFW_KEY_ESCAPE) glfwSetWindowShouldClose(window, 1);
  }
  input.pressed.clear();
  double mx = 0, my = 0;
  glfwGetCursorPos(window, &mx, &my);
  const bool down =
      glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS && !ImGui::GetIO().WantCaptureMouse;
  if (down && input.dragging) {
    s.azimuth -= 0.4 * (mx - input.x);
    s.elevation = std::clamp(s.elevation + 0.4 * (my - input.y), -89.0, 89.0);
  }
  input.dragging = down, input.x = mx, input.y = my;
  if (input.scroll != 0) s.size = std::clamp(s.size * std::pow(1.15, input.scroll), 2.0, 8192.0), input.scroll = 0;
}

// The overlay: what is drawn, and the controls of the variant, light, roughness and exposure.
void drawOverlay(ViewState& s, const Asset& asset, int lod, size_t triangles, double frame_ms) {
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
  ImGui::Begin("aplod");
  ImGui::Text("LOD %d of %zu: %zu triangles", lod, asset.manifest.lods.size() - 1, triangles);
  ImGui::Text("projected size %.0f px, frame %.2f ms", s.size, frame_ms);
  int variant = static_cast<int>(s.variant);
  const char* names[] = {"V0 coarse", "V1 normal-map", "V2 toksvig", "V3 moments", "V4 moments+horizon", "V5 full"};
  if (ImGui::Combo("variant (0-5)", &variant, names, 6)) s.variant = static_cast<Variant>(variant);
  float light[2] = {float(s.light_azimuth), float(s.light_elevation)};
  if (ImGui::SliderFloat2("light az, el", light, -180, 180))
    s.light_azimuth = light[0], s.light_elevation = std::clamp(light[1], -90.0f, 90.0f);
  ImGui::SliderFloat("roughness scale", &s.roughness_scale, 0.1f, 4.0f);
  ImGui::SliderFloat("exposure", &s.exposure, 0.1f, 20.0f);
  ImGui::Checkbox("wireframe (W)", &s.wireframe);
  ImGui::TextUnformatted("drag: orbit, wheel: zoom, F1-F4: 1024/256/64/16 px");
  ImGui::End();
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

// The window's framebuffer, overlay included (already display-encoded), as a PNG.
Result<void> captureWindow(const std::string& path, int width, int height) {
  std::vector<unsigned char> bytes(static_cast<size_t>(width) * height * 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, bytes.data());
  std::vector<float> rgb(bytes.size());
  for (int y = 0; y < height; ++y)
    for (int i = 0; i < width * 3; ++i)
      rgb[static_cast<size_t>(y) * width * 3 + i] = bytes[static_cast<size_t>(height - 1 - y) * width * 3 + i] / 255.0f;
  return writePng(path, width, height, rgb);
}

Result<void> frameLoop(GLFWwindow* window, const ViewRenderer& renderer, const Asset& asset, ViewState s,
                       long long frames, const std::string& capture) {
  std::map<int, std::unique_ptr<GpuLod>> uploaded;
  int current = -1;
  double frame_ms = 0;
  for (long long frame = 0; !glfwWindowShouldClose(window) && (frames <= 0 || frame < frames); ++frame) {
    const double start = glfwGetTime();
    glfwPollEvents();
    applyInput(window, s);
    int width = 0, height = 0;
    glfwGetFramebufferSize(window, &width, &height);
    const int lod = lodWithHysteresis(asset.manifest, s.size, current);
    if (!uploaded.count(lod)) {
      auto up = GpuLod::upload(asset, lod, 16.0f);
      if (!up) return up.error();
      uploaded[lod] = std::move(up).value();
    }
    current = lod;
    glViewport(0, 0, width, height);
    glClearColor(0.08f, 0.08f, 0.09f, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    if (width > 0 && height > 0) {
      ViewRenderer::Frame f = frameOf(asset, s, width, height);
      f.tone_map = true;
      f.exposure = s.exposure;
      renderer.draw(*uploaded[lod], f);
    }
    drawOverlay(s, asset, lod, uploaded[lod]->triangles(), frame_ms);
    if (!capture.empty() && frames > 0 && frame == frames - 1)
      if (auto ok = captureWindow(capture, width, height); !ok) return ok;
    glfwSwapBuffers(window);
    frame_ms = 1000 * (glfwGetTime() - start);
  }
  return {};
}

}  // namespace

Result<void> runWindow(const Asset& asset, ViewState state, int width, int height, long long frames,
                       const std::string& capture) {
  if (!(state.exposure > 0)) state.exposure = 3;
  auto window = openWindow("aplod view " + asset.folder, width, height);
  if (!window) return window.error();
  Result<void> status;
  {
    auto renderer = ViewRenderer::create();
    startOverlay(window.value());
    status = renderer ? frameLoop(window.value(), *renderer.value(), asset, state, frames, capture) : renderer.error();
    stopOverlay();
  }  // the GL objects go while the context is current
  glfwDestroyWindow(window.value());
  glfwTerminate();
  return status;
}

}  // namespace aplod
