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
#include "viewer/gl_context.h"

namespace aplod {

namespace {

// Input the GLFW callbacks collect between frames (GLFW calls them without a context
// pointer we could use here: they chain to ImGui's, installed first).
struct Input {
  bool dragging = false, dragging_divider = false;
  double x = 0, y = 0;
  double scroll = 0;
  std::vector<int> pressed;
};
Input input;

constexpr double kPresetSizes[] = {1024, 256, 64, 16};
constexpr int kMagnifiedSource = 32, kMagnification = 8;  // the magnifier: 32 x 32 pixels, 8 times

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

// Keys, drags and the wheel since the last frame, applied to the view (`levels`: the
// asset's levels, which L cycles through after the manifest's choice).
void applyInput(GLFWwindow* window, ViewState& s, int levels) {
  for (int key : input.pressed) {
    if (key >= GLFW_KEY_0 && key <= GLFW_KEY_5) s.variant = static_cast<Variant>(key - GLFW_KEY_0);
    if (key >= GLFW_KEY_F1 && key <= GLFW_KEY_F4) s.size = kPresetSizes[key - GLFW_KEY_F1];
    if (key == GLFW_KEY_W) s.wireframe = !s.wireframe;
    if (key == GLFW_KEY_L) s.lod = s.lod + 1 >= levels ? -1 : s.lod + 1;
    if (key == GLFW_KEY_S) s.split = !s.split;
    if (key == GLFW_KEY_M) s.magnifier = !s.magnifier;
    if (key == GLFW_KEY_ESCAPE) glfwSetWindowShouldClose(window, 1);
  }
  input.pressed.clear();
  double mx = 0, my = 0;
  glfwGetCursorPos(window, &mx, &my);
  int window_width = 1, window_height = 1;
  glfwGetWindowSize(window, &window_width, &window_height);
  const bool down =
      glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS && !ImGui::GetIO().WantCaptureMouse;
  // A press within 6 pixels of the split view's divider drags it; anywhere else it orbits.
  if (down && !input.dragging) input.dragging_divider = s.split && std::abs(mx - s.split_at * window_width) <= 6;
  if (down && input.dragging) {
    if (input.dragging_divider) {
      s.split_at = std::clamp(mx / std::max(window_width, 1), 0.0, 1.0);
    } else {
      s.azimuth -= 0.4 * (mx - input.x);
      s.elevation = std::clamp(s.elevation + 0.4 * (my - input.y), -89.0, 89.0);
    }
  }
  if (!down) input.dragging_divider = false;
  input.dragging = down, input.x = mx, input.y = my;
  if (input.scroll != 0) s.size = std::clamp(s.size * std::pow(1.15, input.scroll), 2.0, 8192.0), input.scroll = 0;
}

// The axis gizmo in the bottom-left corner: the source file's x, y and z axes as the view
// sees them (a +Y-up file was turned to aplod's +Z up: its y is up on screen).
void drawGizmo(const Camera& camera, UpAxis up) {
  ImDrawList* list = ImGui::GetForegroundDrawList();
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  const ImVec2 origin(56, size.y - 56);
  struct Axis {
    glm::dvec3 direction;
    const char* name;
    ImU32 colour;
  };
  // The file's axes in aplod's frame: (x, y, z) of a +Y-up file became (x, -z, y).
  const bool y_up = up == UpAxis::Y;
  const Axis axes[3] = {{{1, 0, 0}, "x", IM_COL32(230, 70, 60, 255)},
                        {y_up ? glm::dvec3(0, 0, 1) : glm::dvec3(0, 1, 0), "y", IM_COL32(90, 200, 80, 255)},
                        {y_up ? glm::dvec3(0, -1, 0) : glm::dvec3(0, 0, 1), "z", IM_COL32(80, 140, 240, 255)}};
  for (const Axis& a : axes) {
    const ImVec2 tip(origin.x + 40 * float(glm::dot(a.direction, camera.right)),
                     origin.y - 40 * float(glm::dot(a.direction, camera.up)));
    list->AddLine(origin, tip, a.colour, 2.5f);
    list->AddText(ImVec2(tip.x + 3, tip.y - 7), a.colour, a.name);
  }
  list->AddText(ImVec2(origin.x - 40, origin.y + 30), IM_COL32(200, 200, 200, 255),
                y_up ? "file axes (+Y up)" : "file axes (+Z up)");
}

// The overlay: what is drawn, and the controls of the variant, light, roughness and exposure.
void drawOverlay(ViewState& s, const Asset& asset, int lod, size_t triangles, double frame_ms, const Camera& camera) {
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  drawGizmo(camera, asset.manifest.source.up);
  if (s.magnifier) {
    // The square the magnifier enlarges, around the cursor.
    const ImVec2 m = ImGui::GetIO().MousePos;
    const float half = 0.5f * kMagnifiedSource / std::max(1.0f, ImGui::GetIO().DisplayFramebufferScale.x);
    ImGui::GetForegroundDrawList()->AddRect(ImVec2(m.x - half, m.y - half), ImVec2(m.x + half, m.y + half),
                                            IM_COL32(255, 255, 255, 200));
  }
  ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
  ImGui::Begin("aplod");
  ImGui::Text("LOD %d of %zu: %zu triangles%s", lod, asset.manifest.lods.size() - 1, triangles,
              s.lod >= 0 ? " (forced)" : "");
  ImGui::Text("projected size %.0f px, frame %.2f ms", s.size, frame_ms);
  std::vector<std::string> levels = {"the manifest's for the size"};
  for (size_t i = 0; i < asset.manifest.lods.size(); ++i) levels.push_back("LOD " + std::to_string(i));
  std::vector<const char*> level_names;
  for (const std::string& l : levels) level_names.push_back(l.c_str());
  int shown = s.lod + 1;
  if (ImGui::Combo("level (L)", &shown, level_names.data(), static_cast<int>(level_names.size()))) s.lod = shown - 1;
  ImGui::Checkbox("split: full mesh | level (S)", &s.split);
  ImGui::SameLine();
  ImGui::Checkbox("magnifier (M)", &s.magnifier);
  int variant = static_cast<int>(s.variant);
  const char* names[] = {"V0 coarse", "V1 normal-map", "V2 toksvig", "V3 moments", "V4 moments+horizon", "V5 full"};
  if (ImGui::Combo("variant (0-5)", &variant, names, 6)) s.variant = static_cast<Variant>(variant);
  float light[2] = {float(s.light_azimuth), float(s.light_elevation)};
  if (ImGui::SliderFloat2("light az, el", light, -180, 180))
    s.light_azimuth = light[0], s.light_elevation = std::clamp(light[1], -90.0f, 90.0f);
  ImGui::SliderFloat("roughness scale", &s.roughness_scale, 0.1f, 4.0f);
  ImGui::SliderFloat("exposure", &s.exposure, 0.1f, 20.0f);
  ImGui::Checkbox("wireframe (W)", &s.wireframe);
  ImGui::TextUnformatted("drag: orbit (the divider: move it), wheel: zoom, F1-F4: 1024/256/64/16 px");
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

// The magnifier: the kMagnifiedSource-pixel square of the framebuffer around the cursor,
// enlarged kMagnification times with nearest-neighbour into the bottom-right corner.
class Magnifier {
 public:
  Magnifier() {
    glGenTextures(1, &texture_);
    glBindTexture(GL_TEXTURE_2D, texture_);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, kMagnifiedSource, kMagnifiedSource, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glGenFramebuffers(1, &framebuffer_);
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture_, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }
  ~Magnifier() {
    glDeleteFramebuffers(1, &framebuffer_);
    glDeleteTextures(1, &texture_);
  }
  Magnifier(const Magnifier&) = delete;
  Magnifier& operator=(const Magnifier&) = delete;

  // (x, y): the cursor in framebuffer pixels, y down.
  void draw(int width, int height, double x, double y) const {
    const int n = kMagnifiedSource, side = n * kMagnification;
    if (width < side + 20 || height < side + 20) return;
    const int x0 = std::clamp(static_cast<int>(x) - n / 2, 0, width - n);
    const int y0 = std::clamp(height - static_cast<int>(y) - n / 2, 0, height - n);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffer_);
    glBlitFramebuffer(x0, y0, x0 + n, y0 + n, 0, 0, n, n, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    const int dx = width - side - 10, dy = 10;
    glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glEnable(GL_SCISSOR_TEST);
    glScissor(dx - 2, dy - 2, side + 4, side + 4);
    glClearColor(1, 1, 1, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);
    glBlitFramebuffer(0, 0, n, n, dx, dy, dx + side, dy + side, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }

 private:
  unsigned texture_ = 0, framebuffer_ = 0;
};

// The ground grid: lines a tenth of the bounding sphere's diameter apart in the plane under
// the full mesh's lowest point, perpendicular to its up axis (aplod's +Z, the file's up
// turned), drawn before the object so that the object hides what is behind it.
class GroundGrid {
 public:
  static Result<std::unique_ptr<GroundGrid>> create(const Asset& asset) {
    auto program = linkProgram(
        "#version 330 core\nlayout(location = 0) in vec3 position;\nuniform mat4 view_projection;\n"
        "void main() { gl_Position = view_projection * vec4(position, 1.0); }\n",
        "#version 330 core\nuniform vec4 colour;\nout vec4 fragment;\nvoid main() { fragment = colour; }\n");
    if (!program) return program.error();
    std::unique_ptr<GroundGrid> g(new GroundGrid());
    g->program_ = program.value();
    const BoundingSphere& sphere = asset.manifest.sphere;
    float low = float(sphere.center.z);
    for (const glm::vec3& p : asset.meshes.front().positions) low = std::min(low, p.z);
    const float step = float(sphere.radius) / 5, reach = 2 * float(sphere.radius);
    const glm::vec3 c(sphere.center.x, sphere.center.y, low);
    std::vector<glm::vec3> lines;
    for (int i = -10; i <= 10; ++i) {
      lines.insert(lines.end(), {c + glm::vec3(i * step, -reach, 0), c + glm::vec3(i * step, reach, 0)});
      lines.insert(lines.end(), {c + glm::vec3(-reach, i * step, 0), c + glm::vec3(reach, i * step, 0)});
    }
    g->vertices_ = static_cast<int>(lines.size());
    glGenVertexArrays(1, &g->vao_);
    glGenBuffers(1, &g->vbo_);
    glBindVertexArray(g->vao_);
    glBindBuffer(GL_ARRAY_BUFFER, g->vbo_);
    glBufferData(GL_ARRAY_BUFFER, static_cast<long>(lines.size() * sizeof(glm::vec3)), lines.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(glm::vec3), nullptr);
    glBindVertexArray(0);
    return g;
  }
  ~GroundGrid() {
    glDeleteBuffers(1, &vbo_);
    glDeleteVertexArrays(1, &vao_);
    glDeleteProgram(program_);
  }
  GroundGrid(const GroundGrid&) = delete;
  GroundGrid& operator=(const GroundGrid&) = delete;

  void draw(const Camera& camera) const {
    glUseProgram(program_);
    const glm::mat4 vp = viewProjection(camera);
    glUniformMatrix4fv(glGetUniformLocation(program_, "view_projection"), 1, GL_FALSE, &vp[0][0]);
    glUniform4f(glGetUniformLocation(program_, "colour"), 0.3f, 0.3f, 0.33f, 1.0f);
    glEnable(GL_DEPTH_TEST);
    glBindVertexArray(vao_);
    glDrawArrays(GL_LINES, 0, vertices_);
    glBindVertexArray(0);
  }

 private:
  GroundGrid() = default;
  unsigned program_ = 0, vao_ = 0, vbo_ = 0;
  int vertices_ = 0;
};

Result<void> frameLoop(GLFWwindow* window, const ViewRenderer& renderer, const Asset& asset, ViewState s,
                       long long frames, const std::string& capture) {
  std::map<int, std::unique_ptr<GpuLod>> uploaded;
  auto level = [&](int lod) -> Result<const GpuLod*> {
    if (!uploaded.count(lod)) {
      auto up = GpuLod::upload(asset, lod, 16.0f);
      if (!up) return up.error();
      uploaded[lod] = std::move(up).value();
    }
    return uploaded[lod].get();
  };
  const Magnifier magnifier;
  auto grid = GroundGrid::create(asset);
  if (!grid) return grid.error();
  int current = -1;
  double frame_ms = 0;
  for (long long frame = 0; !glfwWindowShouldClose(window) && (frames <= 0 || frame < frames); ++frame) {
    const double start = glfwGetTime();
    glfwPollEvents();
    applyInput(window, s, static_cast<int>(asset.manifest.lods.size()));
    int width = 0, height = 0;
    glfwGetFramebufferSize(window, &width, &height);
    const int lod = shownLod(asset.manifest, s, current);
    auto shown = level(lod);
    if (!shown) return shown.error();
    current = lod;
    glViewport(0, 0, width, height);
    glClearColor(0.08f, 0.08f, 0.09f, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    ViewRenderer::Frame f = frameOf(asset, s, std::max(width, 1), std::max(height, 1));
    if (width > 0 && height > 0) {
      f.tone_map = true;
      f.exposure = s.exposure;
      grid.value()->draw(f.camera);
      if (s.split) {
        auto full = level(0);
        if (!full) return full.error();
        drawSplit(renderer, *full.value(), *shown.value(), f, s.split_at, glm::vec4(1.0f));
      } else {
        renderer.draw(*shown.value(), f);
      }
      if (s.magnifier) {
        double mx = 0, my = 0;
        glfwGetCursorPos(window, &mx, &my);
        int window_width = 1, window_height = 1;
        glfwGetWindowSize(window, &window_width, &window_height);
        magnifier.draw(width, height, mx * width / std::max(window_width, 1), my * height / std::max(window_height, 1));
      }
    }
    drawOverlay(s, asset, lod, shown.value()->triangles(), frame_ms, f.camera);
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
