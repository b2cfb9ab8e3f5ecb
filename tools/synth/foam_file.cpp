#include "foam_file.hpp"

#include <charconv>
#include <stdexcept>

namespace cfdtiles::synth {

OutFile::OutFile(const std::filesystem::path& path, const FoamFormat& fmt) : path_(path), fmt_(fmt) {
  if (fmt.gzip) path_ += ".gz";
  file_ = std::fopen(path_.c_str(), "wb");
  if (!file_) throw std::runtime_error(path_.string() + ": cannot create: " + std::strerror(errno));
  buf_.reserve(kBuf);
  if (fmt.gzip) {
    // windowBits 15 + 16: a gzip wrapper, which is what OpenFOAM's writeCompression produces.
    if (deflateInit2(&z_, fmt.gzip_level, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
      throw std::runtime_error(path_.string() + ": zlib deflateInit2 failed");
    deflating_ = true;
    zbuf_.resize(kBuf);
  }
}

OutFile::~OutFile() {
  if (deflating_) deflateEnd(&z_);
  if (file_) std::fclose(file_);
}

void OutFile::write_out(const void* data, size_t n) {
  if (!deflating_) {
    if (n && std::fwrite(data, 1, n, file_) != n)
      throw std::runtime_error(path_.string() + ": write failed: " + std::strerror(errno));
    bytes_ += n;
    return;
  }
  z_.next_in = static_cast<Bytef*>(const_cast<void*>(data));
  z_.avail_in = static_cast<uInt>(n);
  do {
    z_.next_out = reinterpret_cast<Bytef*>(zbuf_.data());
    z_.avail_out = static_cast<uInt>(zbuf_.size());
    deflate(&z_, Z_NO_FLUSH);
    const size_t produced = zbuf_.size() - z_.avail_out;
    if (produced && std::fwrite(zbuf_.data(), 1, produced, file_) != produced)
      throw std::runtime_error(path_.string() + ": write failed: " + std::strerror(errno));
    bytes_ += produced;
  } while (z_.avail_in > 0 || z_.avail_out == 0);
}

void OutFile::flush(bool finish) {
  write_out(buf_.data(), buf_.size());
  buf_.clear();
  if (!finish || !deflating_) return;
  int rc = Z_OK;
  do {
    z_.next_out = reinterpret_cast<Bytef*>(zbuf_.data());
    z_.avail_out = static_cast<uInt>(zbuf_.size());
    rc = deflate(&z_, Z_FINISH);
    const size_t produced = zbuf_.size() - z_.avail_out;
    if (produced && std::fwrite(zbuf_.data(), 1, produced, file_) != produced)
      throw std::runtime_error(path_.string() + ": write failed: " + std::strerror(errno));
    bytes_ += produced;
  } while (rc == Z_OK);
  if (rc != Z_STREAM_END) throw std::runtime_error(path_.string() + ": zlib deflate failed");
}

uint64_t OutFile::close() {
  flush(true);
  if (std::fclose(file_) != 0) {
    file_ = nullptr;
    throw std::runtime_error(path_.string() + ": close failed: " + std::strerror(errno));
  }
  file_ = nullptr;
  return bytes_;
}

void OutFile::label_ascii(int64_t v) {
  char tmp[24];
  auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
  append(tmp, static_cast<size_t>(r.ptr - tmp));
}

void OutFile::ascii_scalar(double v) {
  char tmp[40];
  std::to_chars_result r = fmt_.precision > 0
                               ? std::to_chars(tmp, tmp + sizeof tmp, v, std::chars_format::general, fmt_.precision)
                               : std::to_chars(tmp, tmp + sizeof tmp, v);
  append(tmp, static_cast<size_t>(r.ptr - tmp));
}

void OutFile::label(int64_t v) {
  if (fmt_.binary) {
    if (fmt_.label_bytes == 4) {
      const int32_t x = static_cast<int32_t>(v);
      append(&x, 4);
    } else {
      append(&v, 8);
    }
    return;
  }
  label_ascii(v);
  append("\n", 1);
}

void OutFile::scalar(double v) {
  if (fmt_.binary) {
    if (fmt_.scalar_bytes == 4) {
      const float x = static_cast<float>(v);
      append(&x, 4);
    } else {
      append(&v, 8);
    }
    return;
  }
  ascii_scalar(v);
  append("\n", 1);
}

void OutFile::vector(double x, double y, double z) {
  if (fmt_.binary) {
    if (fmt_.scalar_bytes == 4) {
      const float f[3] = {static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)};
      append(f, sizeof f);
    } else {
      const double d[3] = {x, y, z};
      append(d, sizeof d);
    }
    return;
  }
  append("(", 1);
  ascii_scalar(x);
  append(" ", 1);
  ascii_scalar(y);
  append(" ", 1);
  ascii_scalar(z);
  append(")\n", 2);
}

void OutFile::begin_list(int64_t n) {
  label_ascii(n);
  put(fmt_.binary ? "\n(" : "\n(\n");
}

void OutFile::end_list() { put(fmt_.binary ? ")" : ")\n"); }

void write_header(OutFile& out, std::string_view cls, std::string_view location, std::string_view object,
                  std::string_view note) {
  const FoamFormat& f = out.format();
  out.put(
      "/*--------------------------------*- C++ -*----------------------------------*\\\n"
      "| =========                 |                                                 |\n"
      "| \\\\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox           |\n"
      "|  \\\\    /   O peration     | Version:  v1912                                 |\n"
      "|   \\\\  /    A nd           | Website:  www.openfoam.com                      |\n"
      "|    \\\\/     M anipulation  |                                                 |\n"
      "\\*---------------------------------------------------------------------------*/\n"
      "FoamFile\n{\n    version     2.0;\n    format      ");
  out.put(f.binary ? "binary" : "ascii");
  out.put(";\n    class       ");
  out.put(cls);
  out.put(";\n");
  if (f.binary) {
    out.put("    arch        \"LSB;label=");
    out.put(f.label_bytes == 4 ? "32" : "64");
    out.put(";scalar=");
    out.put(f.scalar_bytes == 4 ? "32" : "64");
    out.put("\";\n");
  }
  if (!note.empty()) {
    out.put("    note        \"");
    out.put(note);
    out.put("\";\n");
  }
  if (!location.empty()) {
    out.put("    location    \"");
    out.put(location);
    out.put("\";\n");
  }
  out.put("    object      ");
  out.put(object);
  out.put(";\n}\n// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n\n");
}

void write_footer(OutFile& out) {
  out.put("\n\n// ************************************************************************* //\n");
}

}  // namespace cfdtiles::synth
