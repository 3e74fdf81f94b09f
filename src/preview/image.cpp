#include "strata/preview/image.h"

#include "strata/atomic_file.h"

#include <png.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfRgbaFile.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace strata::preview {

namespace {

std::string lower_extension(const std::string& path) {
    std::string e = std::filesystem::path(path).extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return e;
}

}  // namespace

unsigned char to_srgb8(double v) {
    if (!(v > 0)) return 0;
    if (v >= 1) return 255;
    const double s = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
    return static_cast<unsigned char>(std::lround(s * 255.0));
}

bool has_exr_extension(const std::string& path) { return lower_extension(path) == ".exr"; }
bool has_png_extension(const std::string& path) { return lower_extension(path) == ".png"; }

namespace {
void write_png_bytes(const std::string& path, const Image& img, const std::vector<unsigned char>& bytes) {
    write_atomically(path, [&](const std::string& tmp) {
        png_image image{};
        image.version = PNG_IMAGE_VERSION;
        image.width = png_uint_32(img.width);
        image.height = png_uint_32(img.height);
        image.format = PNG_FORMAT_RGB;
        if (!png_image_write_to_file(&image, tmp.c_str(), 0, bytes.data(), 0, nullptr))
            throw std::runtime_error(path + ": cannot write PNG (" + image.message + ")");
    });
}
}  // namespace

void encode_pixel(const View& view, const float linear[3], unsigned char out[3]) {
    const double in[3] = {linear[0], linear[1], linear[2]};
    double display[3];
    apply_view(view, in, display);
    for (int c = 0; c < 3; ++c) out[c] = to_srgb8(display[c]);
}

void write_png(const std::string& path, const Image& img, const View& view) {
    std::vector<unsigned char> bytes(img.rgb.size());
    for (std::size_t i = 0; i + 2 < bytes.size(); i += 3) encode_pixel(view, &img.rgb[i], &bytes[i]);
    write_png_bytes(path, img, bytes);
}

void write_png(const std::string& path, const Image& img, bool display, double exposure) {
    if (!display) return write_png(path, img, View{ViewTransform::Clamp, exposure});
    std::vector<unsigned char> bytes(img.rgb.size());
    for (std::size_t i = 0; i < bytes.size(); ++i)
        bytes[i] = static_cast<unsigned char>(std::lround(std::clamp(double(img.rgb[i]), 0.0, 1.0) * 255.0));
    write_png_bytes(path, img, bytes);
}

void write_exr(const std::string& path, const Image& img) {
    write_atomically(path, [&](const std::string& tmp) {
        try {
            Imf::Header header(img.width, img.height);
            for (const char* c : {"R", "G", "B"}) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
            Imf::OutputFile file(tmp.c_str(), header);
            Imf::FrameBuffer fb;
            const std::size_t xs = 3 * sizeof(float), ys = xs * std::size_t(img.width);
            auto* base = const_cast<char*>(reinterpret_cast<const char*>(img.rgb.data()));
            fb.insert("R", Imf::Slice(Imf::FLOAT, base, xs, ys));
            fb.insert("G", Imf::Slice(Imf::FLOAT, base + sizeof(float), xs, ys));
            fb.insert("B", Imf::Slice(Imf::FLOAT, base + 2 * sizeof(float), xs, ys));
            file.setFrameBuffer(fb);
            file.writePixels(img.height);
        } catch (const std::exception& e) {
            throw std::runtime_error(path + ": cannot write OpenEXR (" + e.what() + ")");
        }
    });
}

Image read_exr(const std::string& path) {
    try {
        {
            // R, G and B channels are read as 32-bit floats whatever their
            // stored type, so a float EXR keeps every bit (the RGBA
            // interface would round it to half, and overflow above 65504).
            Imf::InputFile file(path.c_str());
            const Imf::ChannelList& ch = file.header().channels();
            if (ch.findChannel("R") && ch.findChannel("G") && ch.findChannel("B")) {
                const Imath::Box2i dw = file.header().dataWindow();
                const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
                Image img(w, h);
                const std::size_t xs = 3 * sizeof(float), ys = xs * std::size_t(w);
                char* base = reinterpret_cast<char*>(img.rgb.data()) - std::ptrdiff_t(dw.min.x) * std::ptrdiff_t(xs) -
                             std::ptrdiff_t(dw.min.y) * std::ptrdiff_t(ys);
                Imf::FrameBuffer fb;
                fb.insert("R", Imf::Slice(Imf::FLOAT, base, xs, ys));
                fb.insert("G", Imf::Slice(Imf::FLOAT, base + sizeof(float), xs, ys));
                fb.insert("B", Imf::Slice(Imf::FLOAT, base + 2 * sizeof(float), xs, ys));
                file.setFrameBuffer(fb);
                file.readPixels(dw.min.y, dw.max.y);
                return img;
            }
        }
        // Luminance or luminance-chroma files: the RGBA interface converts them.
        Imf::RgbaInputFile file(path.c_str());
        const Imath::Box2i dw = file.dataWindow();
        const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
        std::vector<Imf::Rgba> px(std::size_t(w) * std::size_t(h));
        file.setFrameBuffer(px.data() - dw.min.x - std::ptrdiff_t(dw.min.y) * w, 1, std::size_t(w));
        file.readPixels(dw.min.y, dw.max.y);
        Image img(w, h);
        for (std::size_t i = 0; i < px.size(); ++i) {
            img.rgb[3 * i] = px[i].r;
            img.rgb[3 * i + 1] = px[i].g;
            img.rgb[3 * i + 2] = px[i].b;
        }
        return img;
    } catch (const std::exception& e) {
        throw std::runtime_error(path + ": cannot read OpenEXR (" + e.what() + ")");
    }
}

// Radiance RGBE: a text header ending in a blank line, "-Y H +X W", then
// scanlines, flat or new-style run-length encoded per component.
Image read_hdr(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot open");
    auto bad = [&](const std::string& why) { return std::runtime_error(path + ": not a Radiance HDR file (" + why + ")"); };
    std::string line;
    if (!std::getline(in, line) || line.rfind("#?", 0) != 0) throw bad("missing #? signature");
    while (std::getline(in, line) && !line.empty()) {
        if (line.rfind("FORMAT=", 0) == 0 && line != "FORMAT=32-bit_rle_rgbe") throw bad("unsupported " + line);
    }
    if (!std::getline(in, line)) throw bad("missing resolution line");
    int w = 0, h = 0;
    char ys[3] = {}, xs[3] = {};
    if (std::sscanf(line.c_str(), "%2s %d %2s %d", ys, &h, xs, &w) != 4 || std::string(ys) != "-Y" ||
        std::string(xs) != "+X" || w <= 0 || h <= 0 || w > 32768 || h > 32768)
        throw bad("unsupported resolution line \"" + line + "\"");
    Image img(w, h);
    std::vector<unsigned char> scan(std::size_t(w) * 4);
    for (int y = 0; y < h; ++y) {
        unsigned char head[4];
        if (!in.read(reinterpret_cast<char*>(head), 4)) throw bad("truncated");
        const bool rle = w >= 8 && w < 32768 && head[0] == 2 && head[1] == 2 && ((head[2] << 8) | head[3]) == w;
        if (!rle) {
            std::copy(head, head + 4, scan.begin());
            if (!in.read(reinterpret_cast<char*>(scan.data() + 4), std::streamsize(scan.size() - 4))) throw bad("truncated");
        } else {
            for (int c = 0; c < 4; ++c) {
                int x = 0;
                while (x < w) {
                    int count = in.get();
                    if (count == EOF) throw bad("truncated");
                    if (count > 128) {
                        count -= 128;
                        const int v = in.get();
                        if (v == EOF || x + count > w) throw bad("bad run");
                        for (int i = 0; i < count; ++i) scan[std::size_t(x++) * 4 + std::size_t(c)] = static_cast<unsigned char>(v);
                    } else {
                        if (count == 0 || x + count > w) throw bad("bad run");
                        for (int i = 0; i < count; ++i) {
                            const int v = in.get();
                            if (v == EOF) throw bad("truncated");
                            scan[std::size_t(x++) * 4 + std::size_t(c)] = static_cast<unsigned char>(v);
                        }
                    }
                }
            }
        }
        for (int x = 0; x < w; ++x) {
            const unsigned char* p = &scan[std::size_t(x) * 4];
            const float f = p[3] ? std::ldexp(1.0f, int(p[3]) - (128 + 8)) : 0.0f;
            float* o = img.at(x, y);
            for (int c = 0; c < 3; ++c) o[c] = (float(p[c]) + 0.5f) * f * (p[3] ? 1.0f : 0.0f);
        }
    }
    return img;
}

Image read_environment_image(const std::string& path) {
    const std::string e = lower_extension(path);
    if (e == ".hdr" || e == ".pic") return read_hdr(path);
    if (e == ".exr") return read_exr(path);
    throw std::runtime_error(path + ": expected an environment map ending in .hdr or .exr");
}

}  // namespace strata::preview
