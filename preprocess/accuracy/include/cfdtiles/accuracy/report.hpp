#pragma once
// The accuracy report as JSON (everything), a Markdown table (the headline numbers) and an
// SVG plot (NRMSE and stored bytes against LoD, one line per dataset/encoding).
#include <nlohmann/json.hpp>
#include <string>

#include "cfdtiles/accuracy/evaluate.hpp"

namespace cfdtiles::accuracy {

nlohmann::json report_json(const Report& r);
std::string report_markdown(const Report& r);
std::string report_svg(const Report& r);

// "f32" when all value quantities share one encoding, else "p:f32,U:q8".
std::string encoding_label(const DatasetReport& d);

}  // namespace cfdtiles::accuracy
