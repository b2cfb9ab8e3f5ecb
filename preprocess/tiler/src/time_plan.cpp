#include "cfdtiles/tiler/time_plan.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>


namespace cfdtiles::build {
namespace {

// Why time `t` cannot be built with `fields`, or empty: a field missing in some piece, or of
// another class than at the first time.
std::string incomplete(const foam::Case& c, const std::string& t,
                       const std::vector<std::pair<std::string, std::string>>& fields) {
  for (size_t i = 0; i < c.piece_count(); ++i) {
    const foam::Piece& piece = c.piece(i);
    std::error_code ec;
    if (!std::filesystem::is_directory(foam::on_disk(piece.root() / t), ec))
      return "no time folder " + (piece.root() / t).string();
    const auto there = piece.fields(t);
    for (const auto& field : fields) {
      // References by name: clang 14 cannot capture a structured binding in a lambda.
      const std::string& name = field.first;
      const std::string& cls = field.second;
      auto it = std::find_if(there.begin(), there.end(), [&](const foam::FieldInfo& g) { return g.name == name; });
      if (it == there.end()) return "no field " + name + " in " + (piece.root() / t).string();
      if (it->cls != cls)
        return "field " + name + " is a " + it->cls + " in " + (piece.root() / t).string() + ", a " + cls +
               " at the first time";
      if (!it->readable()) return "field " + name + " in " + (piece.root() / t).string() + " cannot be read: " + it->unreadable;
    }
  }
  return {};
}

}  // namespace

TimePlan plan_times(const foam::Case& c, const TimeRequest& request) {
  TimePlan plan;
  std::vector<std::string> chosen =
      c.select_times(request.existing && !request.selection_given ? std::string("all") : request.selection);
  if (request.existing) {
    const auto& have = *request.existing;
    const double last = std::stod(have.back());
    const std::set<std::string> in_dataset(have.begin(), have.end());
    std::vector<std::string> later;
    for (const auto& t : chosen) {
      if (in_dataset.count(t)) continue;
      if (std::stod(t) > last)
        later.push_back(t);
      else
        plan.before_end.push_back(t);
    }
    if (!plan.before_end.empty() && request.selection_given)
      throw std::runtime_error("--append adds times after the dataset's last time " + have.back() + "; " +
                               foam::Case::list_text(plan.before_end) +
                               " would come before it (rebuild with --force to include them)");
    chosen = std::move(later);
    if (chosen.empty()) return plan;  // nothing new
  }
  foam::QuantityOptions qo;
  qo.grad_scheme = request.grad_scheme;
  plan.quantities = std::make_unique<foam::Quantities>(c, chosen.front(), request.fields, qo);
  const auto inputs = plan.quantities->input_fields();
  for (const auto& t : chosen) {
    std::string why = incomplete(c, t, inputs);
    if (why.empty()) {
      plan.times.push_back(t);
      continue;
    }
    if (!request.skip_incomplete)
      throw std::runtime_error("time " + t + ": " + why +
                               "; choose fields every time has (--fields), or pass --skip-incomplete-times");
    plan.skipped.push_back(t + " (" + why + ")");
  }
  if (plan.times.empty())
    throw std::runtime_error(c.dir().string() + ": every selected time lacks a field (" +
                             foam::Case::list_text(plan.skipped) + ")");
  if (auto moving = c.time_mesh(plan.times.back()))
    throw std::runtime_error(moving->string() +
                             ": the mesh changes with time (a polyMesh inside a time folder); a dataset holds one "
                             "static mesh, so moving or changing meshes are not supported");
  return plan;
}

}  // namespace cfdtiles::build
