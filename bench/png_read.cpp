#include "png_read.h"

#include <zlib.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace peabody::bench {

namespace {

uint32_t big_endian(const uint8_t* p) {
    return static_cast<uint32_t>(p[0]) << 24 | static_cast<uint32_t>(p[1]) << 16 | static_cast<uint32_t>(p[2]) << 8 |
           p[3];
}

// The Paeth predictor of the PNG specification (filter type 4).
uint8_t paeth(int a, int b, int c) {
    const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
    if (pa <= pb && pa <= pc) return static_cast<uint8_t>(a);
    return static_cast<uint8_t>(pb <= pc ? b : c);
}

// Undoes each row's filter in place; `rows` holds, per row, its filter type
// byte and then its bytes.
void unfilter(std::vector<uint8_t>& rows, std::vector<uint8_t>& out, size_t row_bytes, size_t height, size_t bpp) {
    out.assign(row_bytes * height, 0);
    for (size_t y = 0; y < height; ++y) {
        const uint8_t type = rows[y * (row_bytes + 1)];
        const uint8_t* in = &rows[y * (row_bytes + 1) + 1];
        uint8_t* row = &out[y * row_bytes];
        const uint8_t* up = y ? &out[(y - 1) * row_bytes] : nullptr;
        for (size_t i = 0; i < row_bytes; ++i) {
            const int a = i >= bpp ? row[i - bpp] : 0, b = up ? up[i] : 0, c = up && i >= bpp ? up[i - bpp] : 0;
            int v = in[i];
            switch (type) {
                case 0:
                    break;
                case 1:
                    v += a;
                    break;
                case 2:
                    v += b;
                    break;
                case 3:
                    v += (a + b) / 2;
                    break;
                case 4:
                    v += paeth(a, b, c);
                    break;
                default:
                    throw std::runtime_error("unknown PNG row filter " + std::to_string(type));
            }
            row[i] = static_cast<uint8_t>(v);
        }
    }
}

}  // namespace

PngImage read_png(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    const std::vector<uint8_t> file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    static const uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (file.size() < 8 || std::memcmp(file.data(), kSignature, 8) != 0) throw std::runtime_error(path + ": not a PNG");
    PngImage image;
    std::vector<uint8_t> compressed;
    bool ended = false;
    // Chunks: length, type, data, CRC (the CRCs are not checked: zlib's own
    // checksum covers the pixels).
    for (size_t at = 8; at + 12 <= file.size() && !ended;) {
        const uint32_t length = big_endian(&file[at]);
        if (at + 12 + length > file.size()) throw std::runtime_error(path + ": a chunk runs past the end");
        const std::string type(reinterpret_cast<const char*>(&file[at + 4]), 4);
        const uint8_t* data = &file[at + 8];
        if (type == "IHDR") {
            if (length < 13) throw std::runtime_error(path + ": short IHDR");
            image.width = static_cast<int>(big_endian(data));
            image.height = static_cast<int>(big_endian(data + 4));
            const int depth = data[8], colour = data[9], interlace = data[12];
            if (depth != 8 || (colour != 2 && colour != 6) || interlace != 0)
                throw std::runtime_error(path + ": not an 8-bit RGB or RGBA PNG without interlacing");
            image.channels = colour == 6 ? 4 : 3;
        } else if (type == "IDAT") {
            compressed.insert(compressed.end(), data, data + length);
        } else if (type == "IEND") {
            ended = true;
        }
        at += 12 + length;
    }
    if (!ended || image.channels == 0 || image.width <= 0 || image.height <= 0)
        throw std::runtime_error(path + ": incomplete PNG");
    const size_t row_bytes = static_cast<size_t>(image.width) * image.channels;
    std::vector<uint8_t> rows((row_bytes + 1) * image.height);
    uLongf size = rows.size();
    if (uncompress(rows.data(), &size, compressed.data(), compressed.size()) != Z_OK || size != rows.size())
        throw std::runtime_error(path + ": the pixels do not decode");
    unfilter(rows, image.pixels, row_bytes, image.height, image.channels);
    return image;
}

}  // namespace peabody::bench
