#include "gltf/ktx2_writer.h"

#include <algorithm>
#include <cstdint>

#include "util/check.h"

namespace aplod {

namespace {

void put(std::string& out, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

void padTo(std::string& out, size_t alignment) {
  while (out.size() % alignment) out.push_back('\0');
}

// The basic data format descriptor of RGBA8: colour model RGBSDA, BT.709 primaries, the
// transfer function, and one 8-bit sample per channel (alpha's flagged linear in sRGB).
std::string dataFormatDescriptor(bool srgb) {
  constexpr int kSamples = 4;
  std::string block;
  put(block, 0, 4);                              // vendor 0 (Khronos), descriptor type 0 (basic)
  put(block, 2, 2);                              // version 2 (KHR_DF_VERSIONNUMBER_1_3)
  put(block, 24 + 16 * kSamples, 2);             // descriptor block size
  put(block, 1, 1);                              // KHR_DF_MODEL_RGBSDA
  put(block, 1, 1);                              // KHR_DF_PRIMARIES_BT709
  put(block, srgb ? 2 : 1, 1);                   // KHR_DF_TRANSFER_SRGB or _LINEAR
  put(block, 0, 1);                              // flags: straight alpha
  put(block, 0, 4);                              // texel block 1 x 1 x 1 x 1 (stored minus one)
  put(block, 4, 1), put(block, 0, 7);            // 4 bytes in plane 0
  const int channels[kSamples] = {0, 1, 2, 15};  // R, G, B, A
  for (int s = 0; s < kSamples; ++s) {
    put(block, 8 * s, 2);                                                 // bit offset
    put(block, 7, 1);                                                     // bit length minus one
    put(block, channels[s] | (srgb && channels[s] == 15 ? 0x10 : 0), 1);  // alpha: KHR_DF_SAMPLE_DATATYPE_LINEAR
    put(block, 0, 4);                                                     // sample position
    put(block, 0, 4);                                                     // lower
    put(block, 255, 4);                                                   // upper
  }
  std::string dfd;
  put(dfd, 4 + block.size(), 4);  // dfdTotalSize
  return dfd + block;
}

std::string keyValueData(const std::string& writer) {
  const std::string key = "KTXwriter";
  std::string pair = key + '\0' + writer + '\0';
  std::string out;
  put(out, pair.size(), 4);
  out += pair;
  padTo(out, 4);
  return out;
}

std::string rgba(const GltfImage& image) {
  CHECK(image.channels == 3 || image.channels == 4);
  std::string out(static_cast<size_t>(image.width) * image.height * 4, '\xff');
  for (size_t i = 0; i < static_cast<size_t>(image.width) * image.height; ++i)
    for (int c = 0; c < image.channels; ++c) out[4 * i + c] = static_cast<char>(image.pixels[i * image.channels + c]);
  return out;
}

}  // namespace

std::string encodeKtx2(const std::vector<GltfImage>& levels, bool srgb, const std::string& writer) {
  CHECK(!levels.empty());
  const int width = levels[0].width, height = levels[0].height;
  for (size_t k = 0; k < levels.size(); ++k) {
    const int w = std::max(1, width >> k), h = std::max(1, height >> k);
    CHECK_EQ(levels[k].width, w);
    CHECK_EQ(levels[k].height, h);
  }
  const std::string dfd = dataFormatDescriptor(srgb), kvd = keyValueData(writer);
  const size_t count = levels.size();
  const size_t header = 12 + 9 * 4 + 4 * 4 + 2 * 8, index = 24 * count;
  const size_t dfd_offset = header + index, kvd_offset = dfd_offset + dfd.size();
  std::string data;  // the levels, smallest first, each 4-byte aligned (RGBA8's texel size)
  std::vector<uint64_t> offsets(count), lengths(count);
  size_t data_start = kvd_offset + kvd.size();
  data_start += (4 - data_start % 4) % 4;
  for (size_t k = count; k-- > 0;) {
    padTo(data, 4);
    offsets[k] = data_start + data.size();
    const std::string texels = rgba(levels[k]);
    lengths[k] = texels.size();
    data += texels;
  }
  std::string out("\xABKTX 20\xBB\r\n\x1A\n", 12);
  put(out, srgb ? kVkFormatR8G8B8A8Srgb : kVkFormatR8G8B8A8Unorm, 4);
  put(out, 1, 4);                                           // typeSize
  put(out, width, 4), put(out, height, 4), put(out, 0, 4);  // pixel width, height, depth
  put(out, 0, 4), put(out, 1, 4);                           // layers, faces
  put(out, count, 4), put(out, 0, 4);                       // levels; no supercompression
  put(out, dfd_offset, 4), put(out, dfd.size(), 4), put(out, kvd_offset, 4), put(out, kvd.size(), 4);
  put(out, 0, 8), put(out, 0, 8);  // no supercompression global data
  for (size_t k = 0; k < count; ++k) put(out, offsets[k], 8), put(out, lengths[k], 8), put(out, lengths[k], 8);
  CHECK_EQ(out.size(), dfd_offset);
  out += dfd + kvd;
  padTo(out, 4);
  CHECK_EQ(out.size(), data_start);
  return out + data;
}

}  // namespace aplod
