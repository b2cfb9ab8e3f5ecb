#pragma once
// One piece of a case (the reconstructed case or one processorN folder).
#include <filesystem>
#include <memory>

#include "cfdtiles/foam/case.hpp"

namespace cfdtiles::foam {

std::shared_ptr<Piece> open_piece(const std::filesystem::path& root);

}  // namespace cfdtiles::foam
