#pragma once
// OpenFOAM's own derived fields as references: postProcess -func NAME run by Debian's OpenFOAM
// (v1912) on a copy of a case (writePrecision 17, ASCII), its results read back in cell order,
// and our Quantities of the same case. A failure carries the tool's output.
#include <filesystem>
#include <string>
#include <vector>

#include "cfdtiles/foam/derive.hpp"

namespace cfdtiles::test {

// /usr/bin/postProcess (and mpirun for decomposed cases) are installed.
bool have_postprocess();

// Copies `dir` (mesh, system, constant and `time`) to `work`, runs postProcess -func FUNC for
// each of `funcs` at `time` (mpirun -np N ... -parallel for a decomposed case) and returns each
// result's values, pieces concatenated in order. Throws std::runtime_error with the tool's output.
std::vector<std::vector<double>> openfoam_fields(const std::filesystem::path& dir, const std::filesystem::path& work,
                                                 const std::string& time, const std::vector<std::string>& funcs,
                                                 const std::vector<std::string>& results);

// Our values of `names` at `time`, pieces concatenated in order.
std::vector<std::vector<double>> our_fields(const std::filesystem::path& dir, const std::string& time,
                                            const std::vector<std::string>& names, const foam::DeriveOptions& opt = {},
                                            const std::string& grad_scheme = "");

// max_i |a_i - b_i| / max_i |b_i| over the components; sizes must agree (else +inf).
double relative_max_error(const std::vector<double>& ours, const std::vector<double>& reference);
double max_abs(const std::vector<double>& v);

// Runs a command through /bin/sh with WM_PROJECT_DIR/FOAM_ETC set; its output goes to `log`.
// Returns the exit status.
int shell(const std::string& command, const std::filesystem::path& log);

}  // namespace cfdtiles::test
