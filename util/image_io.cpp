#include "util/image_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "util/check.h"
#include "util/file_io.h"

namespace aplod {

namespace {

// `pixels` encoded in memory by OpenImageIO's writer for `name`'s extension (its error
// message, or "cannot write", on failure).
Result<std::string> encodeImage(const std::string& name, const OIIO::ImageSpec& spec, const void* pixels,
                                OIIO::TypeDesc format) {
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput memory(bytes);
  auto out = OIIO::ImageOutput::create(name);
  if (!out) return Error{"cannot write: " + OIIO::geterror()};
  if (!out->set_ioproxy(&memory) || !out->open(name, spec) || !out->write_image(format, pixels) || !out->close()) {
    const std::string message = out->geterror();
    return Error{message.empty() ? "cannot write" : message};
  }
  return std::string(bytes.begin(), bytes.end());
}

// Encodes `pixels` in memory, in the format of `path`'s extension, then writes the file
// atomically: OpenImageIO's writers never write to the disk themselves, so that a failed
// write (a full disk) is our error like any other, and OpenEXR may compress in its own
// threads (setImageThreads), where a write of its own that fails waits forever.
Result<void> writeImage(const std::string& path, const OIIO::ImageSpec& spec, const void* pixels,
                        OIIO::TypeDesc format) {
  auto bytes = encodeImage("memory" + std::filesystem::path(path).extension().string(), spec, pixels, format);
  if (!bytes) return Error{path + ": " + bytes.error().message};
  return writeFileAtomic(path, bytes.value());
}

}  // namespace

Result<void> writeImageExr(const std::string& path, const Image& image,
                           const std::map<std::string, double>& attributes) {
  OIIO::ImageSpec spec(image.width, image.height, 4, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"R", "G", "B", "A"};
  spec.alpha_channel = 3;
  spec.attribute("compression", "zip");
  spec.attribute("DateTime", "");
  // As text with 17 digits: doubles come back bit for bit.
  for (const auto& [name, value] : attributes) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", value);
    spec.attribute("aplod:" + name, std::string(text));
  }
  std::vector<float> pixels(image.pixelCount() * 4);
  for (size_t i = 0; i < image.pixelCount(); ++i) {
    for (int c = 0; c < 3; ++c) pixels[4 * i + c] = image.rgb[i][c];
    pixels[4 * i + 3] = image.coverage[i];
  }
  return writeImage(path, spec, pixels.data(), OIIO::TypeDesc::FLOAT);
}

Result<ImageFile> readImageExr(const std::string& path, const std::vector<std::string>& attributes) {
  if (auto size = regularFileSize(path); !size) return size.error();
  auto in = OIIO::ImageInput::open(path);
  if (!in) return Error{path + ": " + OIIO::geterror()};
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.nchannels != 4 || spec.width <= 0 || spec.height <= 0) return Error{path + ": not an RGBA image"};
  ImageFile f;
  f.image = Image(spec.width, spec.height);
  std::vector<float> pixels(static_cast<size_t>(spec.width) * spec.height * 4);
  if (!in->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, pixels.data())) return Error{path + ": " + in->geterror()};
  for (size_t i = 0; i < f.image.pixelCount(); ++i) {
    f.image.rgb[i] = glm::vec3(pixels[4 * i], pixels[4 * i + 1], pixels[4 * i + 2]);
    f.image.coverage[i] = pixels[4 * i + 3];
    if (!std::isfinite(f.image.rgb[i].x + f.image.rgb[i].y + f.image.rgb[i].z + f.image.coverage[i]))
      return Error{path + ": a pixel is not finite"};
  }
  for (const std::string& name : attributes) {
    const std::string text = spec.get_string_attribute("aplod:" + name);
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(value)) return Error{path + ": no aplod:" + name + " attribute"};
    f.attributes[name] = value;
  }
  in->close();
  return f;
}

Result<void> writePng(const std::string& path, int width, int height, const std::vector<float>& rgb) {
  OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
  std::vector<unsigned char> pixels(rgb.size());
  for (size_t i = 0; i < rgb.size(); ++i)
    pixels[i] =
        static_cast<unsigned char>(std::lround(std::clamp(std::isfinite(rgb[i]) ? rgb[i] : 0.0f, 0.0f, 1.0f) * 255));
  return writeImage(path, spec, pixels.data(), OIIO::TypeDesc::UINT8);
}

Result<std::string> encodePng(int width, int height, int channels, const std::vector<unsigned char>& pixels) {
  CHECK(channels >= 1 && channels <= 4);
  CHECK_EQ(pixels.size(), static_cast<size_t>(width) * height * channels);
  auto bytes = encodeImage("memory.png", OIIO::ImageSpec(width, height, channels, OIIO::TypeDesc::UINT8), pixels.data(),
                           OIIO::TypeDesc::UINT8);
  if (!bytes) return Error{"PNG encoder: " + bytes.error().message};
  return bytes;
}

namespace {

// An image file in memory decoded by OpenImageIO, the reader picked by `name`'s extension:
// its channels as stored, 8 bits each, or 16 where the file has more and `eight_bit` is not set.
Result<DecodedImage> decodeInMemory(std::string_view bytes, const char* name, bool eight_bit,
                                    const std::function<Result<void>(int width, int height, int channels)>& before) {
  OIIO::Filesystem::IOMemReader proxy(bytes.data(), bytes.size());
  OIIO::ImageSpec config;
  OIIO::Filesystem::IOProxy* proxy_ptr = &proxy;
  config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy_ptr);
  auto in = OIIO::ImageInput::open(name, &config);
  if (!in) return Error{"cannot decode it: " + OIIO::geterror()};
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth > 1) return Error{"not a 2D image"};
  if (before)
    if (auto ok = before(spec.width, spec.height, spec.nchannels); !ok) return ok.error();
  DecodedImage image;
  image.width = spec.width, image.height = spec.height, image.channels = spec.nchannels;
  image.bits = !eight_bit && spec.format.size() >= 2 ? 16 : 8;
  image.bytes.resize(size_t(image.width) * image.height * image.channels * (image.bits / 8));
  if (!in->read_image(0, 0, 0, image.channels, image.bits == 16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8,
                      image.bytes.data()))
    return Error{"cannot decode it: " + in->geterror()};
  return image;
}

}  // namespace

Result<DecodedPng> decodePng(const std::string& bytes) {
  auto image = decodeInMemory(bytes, "memory.png", true, {});
  if (!image) return Error{"PNG decoder: " + image.error().message};
  return DecodedPng{image.value().width, image.value().height, image.value().channels, std::move(image.value().bytes)};
}

float srgbEncode(float x) {
  x = std::clamp(std::isfinite(x) ? x : 0.0f, 0.0f, 1.0f);
  return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1 / 2.4f) - 0.055f;
}

Result<DecodedImage> decodeImageBytes(std::string_view bytes,
                                      const std::function<Result<void>(int width, int height, int channels)>& before) {
  const char* name = bytes.substr(0, 8) == std::string_view("\x89PNG\r\n\x1a\n", 8) ? "memory.png"
                     : bytes.substr(0, 3) == "\xff\xd8\xff"                         ? "memory.jpg"
                     : bytes.substr(0, 2) == "BM"                                   ? "memory.bmp"
                                                                                    : nullptr;
  if (!name) return Error{"not a PNG, JPEG or BMP image"};
  return decodeInMemory(bytes, name, false, before);
}

void setImageThreads(int threads) {
  OIIO::attribute("threads", threads);
  // OpenEXR compresses a file's tiles in `threads` worker threads. When a write fails under
  // them (a full disk: ENOSPC, EIO) OpenEXR 3.1's TiledOutputFile::writeTiles waits on them
  // forever (found by Reliability.AWriteThatFailsAnywhereLeavesTheOldAssetOrNone): every EXR
  // is encoded into memory and written by us (writeImage, writeMapFile), so none fails there.
  OIIO::attribute("exr_threads", threads);
}

glm::vec3 heatColor(double value) {
  const float t = static_cast<float>(std::clamp(std::isfinite(value) ? value : 1.0, 0.0, 1.0)) * 3;
  return glm::vec3(std::min(t, 1.0f), std::clamp(t - 1, 0.0f, 1.0f), std::clamp(t - 2, 0.0f, 1.0f));
}

}  // namespace aplod
