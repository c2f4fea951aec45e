// aplod view: the asset in an OpenGL window (GLFW, Dear ImGui overlay) or, with
// --screenshot, one frame rendered headless (EGL, surfaceless Mesa) into a PNG.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <vector>

#include <GL/glew.h>
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include "cli/cli.h"
#include "verify/image_io.h"
#include "verify/render.h"
#include "viewer/gl_context.h"
#include "viewer/view_renderer.h"

namespace aplod::cli {

namespace {

struct ViewState {
  double azimuth = 30, elevation = 30, size = 256;
  double light_azimuth = 60, light_elevation = 45;
  Variant variant = Variant::Full;
  float roughness_scale = 1, exposure = 3;
  bool wireframe = false;
};

// The LOD for `size` with hysteresis: the current one is kept while the size stays within
// 10% beyond its switch sizes, so that a size hovering at a switch does not flicker.
int lodWithHysteresis(const AssetManifest& m, double size, int current) {
  const int wanted = selectLod(m, size);
  if (current < 0 || current >= static_cast<int>(m.lods.size()) || wanted == current) return wanted;
  auto serves = [&](int lod, double s) {  // lod is the manifest's choice at s
    return selectLod(m, s) == lod;
  };
  if (serves(current, size * 1.1) || serves(current, size / 1.1)) return current;
  return wanted;
}

// What the renderer needs from the view state for a width x height frame (linear radiance).
ViewRenderer::Frame frameOf(const Asset& asset, const ViewState& s, int width, int height) {
  ViewRenderer::Frame f;
  f.camera = viewerCamera(asset.manifest.sphere, Mesh{}, s.azimuth, s.elevation, s.size, width, height);
  f.light = directionFromAngles(s.light_azimuth, s.light_elevation);
  f.variant = s.variant;
  f.material = asset.manifest.material;
  f.roughness_scale = s.roughness_scale;
  f.wireframe = s.wireframe;
  return f;
}

// The exposure that maps the 99th percentile of the covered pixels to 0.85.
float autoExposure(const std::vector<glm::vec4>& pixels) {
  std::vector<float> values;
  for (const glm::vec4& p : pixels)
    if (p.a > 0) values.push_back((p.r + p.g + p.b) / 3);
  if (values.empty()) return 1;
  const size_t k = std::min(values.size() - 1, values.size() * 99 / 100);
  std::nth_element(values.begin(), values.begin() + static_cast<long>(k), values.end());
  return values[k] > 0 ? 0.85f / values[k] : 1.0f;
}

int screenshot(const Asset& asset, const ViewState& s, int width, int height, const std::string& path) {
  auto gl = OffscreenGl::create(width, height);
  if (!gl) {
    std::cerr << "aplod view: " << gl.error().message << "\n";
    return kExitFailure;
  }
  auto renderer = ViewRenderer::create();
  if (!renderer) {
    std::cerr << "aplod view: " << renderer.error().message << "\n";
    return kExitFailure;
  }
  const int index = selectLod(asset.manifest, s.size);
  auto lod = GpuLod::upload(asset, index, 16.0f);
  if (!lod) {
    std::cerr << "aplod view: " << lod.error().message << "\n";
    return kExitFailure;
  }
  glViewport(0, 0, width, height);
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  renderer.value()->draw(*lod.value(), frameOf(asset, s, width, height));
  const std::vector<glm::vec4> pixels = gl.value()->readPixels();
  const float exposure = s.exposure > 0 ? s.exposure : autoExposure(pixels);
  std::vector<float> rgb(static_cast<size_t>(width) * height * 3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const glm::vec4 p = pixels[static_cast<size_t>(height - 1 - y) * width + x];  // GL rows are bottom-up
      for (int c = 0; c < 3; ++c) rgb[(static_cast<size_t>(y) * width + x) * 3 + c] = srgbEncode(p[c] * exposure);
    }
  if (auto ok = writePng(path, width, height, rgb); !ok) {
    std::cerr << "aplod view: " << ok.error().message << "\n";
    return kExitFailure;
  }
  std::cout << "view: " << asset.folder << ": LOD " << index << " (" << withCommas(lod.value()->triangles()) << " triangles), "
            << variantId(s.variant) << " " << variantName(s.variant) << ", " << numberText(s.size) << " px, " << gl.value()->renderer()
            << " -> " << path << "\n";
  return kExitOk;
}

struct Mouse {
  bool dragging = false;
  double x = 0, y = 0;
  double scroll = 0;
};

int interactive(const Asset& asset, ViewState s, int width, int height, long long frames, const std::string& capture) {
  if (!(s.exposure > 0)) s.exposure = 3;
  if (!glfwInit()) {
    std::cerr << "aplod view: cannot open a window (no display? use --screenshot FILE.png, which needs none)\n";
    return kExitFailure;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  GLFWwindow* window = glfwCreateWindow(width, height, ("aplod view " + asset.folder).c_str(), nullptr, nullptr);
  if (!window) {
    glfwTerminate();
    std::cerr << "aplod view: cannot create an OpenGL 3.3 core window\n";
    return kExitFailure;
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(1);
  glewExperimental = GL_TRUE;
  if (glewInit() != GLEW_OK) {
    glfwDestroyWindow(window);
    glfwTerminate();
    std::cerr << "aplod view: GLEW cannot load OpenGL\n";
    return kExitFailure;
  }
  glGetError();  // GLEW's probe leaves GL_INVALID_ENUM on core profiles
  int status = kExitOk;
  {
    std::unique_ptr<ViewRenderer> renderer;
    if (auto created = ViewRenderer::create(); created) {
      renderer = std::move(created).value();
    } else {
      std::cerr << "aplod view: " << created.error().message << "\n";
      status = kExitFailure;
    }
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
    // Our callbacks chain to ImGui's (installed first, with install_callbacks = true).
    static Mouse mouse;
    static std::vector<int> pressed;
    glfwSetScrollCallback(window, [](GLFWwindow* w, double dx, double dy) {
      ImGui_ImplGlfw_ScrollCallback(w, dx, dy);
      if (!ImGui::GetIO().WantCaptureMouse) mouse.scroll += dy;
    });
    glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int scancode, int action, int mods) {
      ImGui_ImplGlfw_KeyCallback(w, key, scancode, action, mods);
      if (action == GLFW_PRESS && !ImGui::GetIO().WantCaptureKeyboard) pressed.push_back(key);
    });
    std::map<int, std::unique_ptr<GpuLod>> uploaded;
    int current = -1;
    double frame_ms = 0;
    const double presets[] = {1024, 256, 64, 16};
    for (long long frame = 0; status == kExitOk && !glfwWindowShouldClose(window) && (frames <= 0 || frame < frames); ++frame) {
      const double start = glfwGetTime();
      glfwPollEvents();
      ImGuiIO& io = ImGui::GetIO();
      for (int key : pressed) {
        if (key >= GLFW_KEY_0 && key <= GLFW_KEY_5) s.variant = static_cast<Variant>(key - GLFW_KEY_0);
        if (key >= GLFW_KEY_F1 && key <= GLFW_KEY_F4) s.size = presets[key - GLFW_KEY_F1];
        if (key == GLFW_KEY_W) s.wireframe = !s.wireframe;
        if (key == GLFW_KEY_ESCAPE) glfwSetWindowShouldClose(window, 1);
      }
      pressed.clear();
      double mx = 0, my = 0;
      glfwGetCursorPos(window, &mx, &my);
      const bool down = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS && !io.WantCaptureMouse;
      if (down && mouse.dragging) {
        s.azimuth -= 0.4 * (mx - mouse.x);
        s.elevation = std::clamp(s.elevation + 0.4 * (my - mouse.y), -89.0, 89.0);
      }
      mouse.dragging = down, mouse.x = mx, mouse.y = my;
      if (mouse.scroll != 0) s.size = std::clamp(s.size * std::pow(1.15, mouse.scroll), 2.0, 8192.0), mouse.scroll = 0;

      int fb_width = 0, fb_height = 0;
      glfwGetFramebufferSize(window, &fb_width, &fb_height);
      const int lod = lodWithHysteresis(asset.manifest, s.size, current);
      if (!uploaded.count(lod)) {
        auto up = GpuLod::upload(asset, lod, 16.0f);
        if (!up) {
          std::cerr << "aplod view: " << up.error().message << "\n";
          status = kExitFailure;
          break;
        }
        uploaded[lod] = std::move(up).value();
      }
      current = lod;
      glViewport(0, 0, fb_width, fb_height);
      glClearColor(0.08f, 0.08f, 0.09f, 1);
      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      if (fb_width > 0 && fb_height > 0) {
        ViewRenderer::Frame f = frameOf(asset, s, fb_width, fb_height);
        f.tone_map = true;
        f.exposure = s.exposure;
        renderer->draw(*uploaded[lod], f);
      }

      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();
      ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
      ImGui::Begin("aplod");
      ImGui::Text("LOD %d of %zu: %zu triangles", lod, asset.manifest.lods.size() - 1, uploaded[lod]->triangles());
      ImGui::Text("projected size %.0f px, frame %.2f ms", s.size, frame_ms);
      int variant = static_cast<int>(s.variant);
      const char* names[] = {"V0 coarse", "V1 normal-map", "V2 toksvig", "V3 moments", "V4 moments+horizon", "V5 full"};
      if (ImGui::Combo("variant (0-5)", &variant, names, 6)) s.variant = static_cast<Variant>(variant);
      float light[2] = {float(s.light_azimuth), float(s.light_elevation)};
      if (ImGui::SliderFloat2("light az, el", light, -180, 180)) s.light_azimuth = light[0], s.light_elevation = std::clamp(light[1], -90.0f, 90.0f);
      ImGui::SliderFloat("roughness scale", &s.roughness_scale, 0.1f, 4.0f);
      ImGui::SliderFloat("exposure", &s.exposure, 0.1f, 20.0f);
      ImGui::Checkbox("wireframe (W)", &s.wireframe);
      ImGui::TextUnformatted("drag: orbit, wheel: zoom, F1-F4: 1024/256/64/16 px");
      ImGui::End();
      ImGui::Render();
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      if (!capture.empty() && frames > 0 && frame == frames - 1) {
        // The window's last frame, overlay included (already display-encoded).
        std::vector<unsigned char> bytes(static_cast<size_t>(fb_width) * fb_height * 3);
        glPixelStorei(GL_PACK_ALIGNMENT, 1);
        glReadPixels(0, 0, fb_width, fb_height, GL_RGB, GL_UNSIGNED_BYTE, bytes.data());
        std::vector<float> rgb(bytes.size());
        for (int y = 0; y < fb_height; ++y)
          for (int i = 0; i < fb_width * 3; ++i)
            rgb[static_cast<size_t>(y) * fb_width * 3 + i] = bytes[static_cast<size_t>(fb_height - 1 - y) * fb_width * 3 + i] / 255.0f;
        if (auto ok = writePng(capture, fb_width, fb_height, rgb); !ok) {
          std::cerr << "aplod view: " << ok.error().message << "\n";
          status = kExitFailure;
        }
      }
      glfwSwapBuffers(window);
      frame_ms = 1000 * (glfwGetTime() - start);
    }
    uploaded.clear();
    renderer.reset();
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  glfwDestroyWindow(window);
  glfwTerminate();
  return status;
}

}  // namespace

int runView(const ParsedArgs& args) {
  const CommandSpec* command = findCommand("view");
  ViewState s;
  const std::string variant = args.text("variant");
  const auto v = parseVariant(variant);
  if (!v) return usageError(command, "--variant: unknown variant '" + variant + "' (V0..V5 or coarse, normal-map, toksvig, moments, moments+horizon, full)");
  s.variant = *v;
  s.size = args.real("size");
  for (const char* name : {"view", "light"}) {
    const auto a = parseAzimuthElevation(args.text(name));
    if (!a) return usageError(command, flagName(name) + ": '" + args.text(name) + "' is not AZ:EL in degrees (elevation -90 to 90)");
    (std::string(name) == "view" ? s.azimuth : s.light_azimuth) = a->x;
    (std::string(name) == "view" ? s.elevation : s.light_elevation) = a->y;
  }
  s.roughness_scale = static_cast<float>(args.real("roughness-scale"));
  s.wireframe = args.given("wireframe");
  s.exposure = static_cast<float>(args.real("exposure"));  // 0: the screenshot picks one
  const int width = static_cast<int>(args.integer("width")), height = static_cast<int>(args.integer("height"));
  auto asset = readAsset(args.positional[0]);
  if (!asset) {
    std::cerr << "aplod view: " << asset.error().message << "\n";
    return kExitFailure;
  }
  const long long frames = args.integer("frames");
  if (args.given("screenshot") && frames == 0) return screenshot(asset.value(), s, width, height, args.text("screenshot"));
  return interactive(asset.value(), s, width, height, frames, args.text("screenshot"));
}

}  // namespace aplod::cli
