#include "viewer/gl_context.h"

#include <GL/glew.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace aplod {
namespace {

TEST(OffscreenGl, CreatesACoreContextWithoutADisplay) {
  auto gl = OffscreenGl::create(64, 32);
  ASSERT_TRUE(gl) << gl.error().message;
  EXPECT_THAT(gl.value()->version(), ::testing::HasSubstr("Core Profile"));
  glClearColor(0.25f, 0.5f, 0.75f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  const auto pixels = gl.value()->readPixels();
  ASSERT_EQ(pixels.size(), 64u * 32u);
  for (const glm::vec4& p : pixels) ASSERT_EQ(p, glm::vec4(0.25f, 0.5f, 0.75f, 1.0f));  // float target: exact
}

// A quad over the left half of clip space covers exactly the left 32 of 64 pixel columns
// (no pixel centre lies on its edges), with the float value the shader wrote.
TEST(OffscreenGl, DrawsWithAShaderIntoTheFloatTarget) {
  auto gl = OffscreenGl::create(64, 64);
  ASSERT_TRUE(gl) << gl.error().message;
  auto program = linkProgram(
      "#version 330 core\nlayout(location = 0) in vec2 p;\nvoid main() { gl_Position = vec4(p, 0.0, 1.0); }\n",
      "#version 330 core\nout vec4 color;\nvoid main() { color = vec4(0.125, 2.5, -1.0, 1.0); }\n");
  ASSERT_TRUE(program) << program.error().message;
  const float quad[] = {-1, -1, 0, -1, 0, 1, -1, -1, 0, 1, -1, 1};
  GLuint vao = 0, vbo = 0;
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glGenBuffers(1, &vbo);
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  glBufferData(GL_ARRAY_BUFFER, sizeof(quad), quad, GL_STATIC_DRAW);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(program.value());
  glDrawArrays(GL_TRIANGLES, 0, 6);
  ASSERT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
  const auto pixels = gl.value()->readPixels();
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const glm::vec4 expected = x < 32 ? glm::vec4(0.125f, 2.5f, -1.0f, 1.0f) : glm::vec4(0.0f);
      ASSERT_EQ(pixels[y * 64 + x], expected) << x << ", " << y;  // HDR and negative values survive
    }
  glDeleteBuffers(1, &vbo);
  glDeleteVertexArrays(1, &vao);
  glDeleteProgram(program.value());
}

// A fragment shader's location 1 lands in the flags attachment, location 0 in the colour.
TEST(OffscreenGl, WritesLocationOneIntoTheFlags) {
  auto gl = OffscreenGl::create(16, 8);
  ASSERT_TRUE(gl) << gl.error().message;
  auto program = linkProgram(
      "#version 330 core\nvoid main() { gl_Position = vec4(float((gl_VertexID & 1) * 4 - 1), "
      "float((gl_VertexID >> 1) * 4 - 1), 0.0, 1.0); }\n",
      "#version 330 core\nlayout(location = 0) out vec4 color;\nlayout(location = 1) out float flag;\n"
      "void main() { color = vec4(2.0); flag = gl_FragCoord.x < 4.0 ? 1.0 : 0.0; }\n");
  ASSERT_TRUE(program) << program.error().message;
  GLuint vao = 0;
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT);
  glUseProgram(program.value());
  glDrawArrays(GL_TRIANGLES, 0, 3);  // one triangle over the whole frame
  ASSERT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
  const auto flags = gl.value()->readFlags();
  const auto pixels = gl.value()->readPixels();
  ASSERT_EQ(flags.size(), 16u * 8u);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 16; ++x) {
      ASSERT_EQ(flags[y * 16 + x], x < 4 ? 1.0f : 0.0f) << x << ", " << y;
      ASSERT_EQ(pixels[y * 16 + x], glm::vec4(2.0f)) << x << ", " << y;
    }
  glDeleteVertexArrays(1, &vao);
  glDeleteProgram(program.value());
}

TEST(OffscreenGl, ShaderErrorsCarryTheLog) {
  auto gl = OffscreenGl::create(8, 8);
  ASSERT_TRUE(gl) << gl.error().message;
  auto program = linkProgram("#version 330 core\nvoid main() { gl_Position = vec4(undefined_thing); }\n",
                             "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n");
  ASSERT_FALSE(program);
  EXPECT_THAT(program.error().message, ::testing::StartsWith("GLSL: vertex shader: "));
  EXPECT_THAT(program.error().message, ::testing::HasSubstr("undefined_thing"));
}

TEST(OffscreenGl, RefusesAbsurdSizes) {
  EXPECT_FALSE(OffscreenGl::create(0, 10));
  EXPECT_FALSE(OffscreenGl::create(100000, 10));
}

}  // namespace
}  // namespace aplod
