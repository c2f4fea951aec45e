aplod_library(util
  SOURCES check.cpp child_process.cpp file_io.cpp format.cpp image_io.cpp memory.cpp sha256.cpp temporaries.cpp text_scan.cpp
  DEPS glm::glm nlohmann_json::nlohmann_json
  PRIVATE_DEPS OpenImageIO::OpenImageIO OpenSSL::Crypto)
