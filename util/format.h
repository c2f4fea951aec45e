// Numbers as aplod's console output writes them.
#pragma once

#include <chrono>
#include <string>

namespace aplod {

// "1,234,567".
std::string withCommas(unsigned long long n);
// `value` with `digits` after the point.
std::string fixed(double value, int digits);
// The shortest of "0.01", "4096", "0.5": no trailing zeros.
std::string numberText(double value);
// "12 B", "3.4 KiB", "56.7 MiB", "1.23 GiB".
std::string bytesText(unsigned long long bytes);
// 9 significant digits (%.9g: any float reads back exactly), a non-finite value as "0":
// sweep.csv's cells, the reference cache's keys, the strips' file names.
std::string floatText(double value);
// "1.23 s" below 10 s, "12.3 s" above.
std::string secondsText(double seconds);
double secondsSince(std::chrono::steady_clock::time_point start);
// `text` where it is valid UTF-8; every byte of an invalid sequence as the four characters
// \xNN (hex) instead, so that a file name Linux allows but JSON cannot hold (a name in
// Latin-1) is still recorded, legibly, in a manifest or a report.
std::string validUtf8(const std::string& text);

}  // namespace aplod
