// A model written and read back through the installed hshfit::io library.
#include <cstdio>
#include <string>

#include "hsh/error.h"
#include "hshfit/model_file.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::string path = argv[1];
  hshfit::Model model;
  model.family = hsh::Family::kIsotropicHsh;
  model.order = 1;
  model.index = hsh::MakeBasis(model.family, 1)->index();
  model.coefficients = Eigen::MatrixXd::Constant(model.n_coefficients(), 1, 0.25);
  model.channels = {"y"};
  model.solver = "llt";
  hshfit::WriteModel(path, model);
  const hshfit::Model back = hshfit::ReadModel(path);
  const bool same = back.coefficients == model.coefficients && back.index == model.index;
  std::printf("consumer_io: %d coefficients read back %s\n", back.n_coefficients(),
              same ? "equal" : "DIFFERENT");
  try {
    hshfit::ReadModel(path + ".missing");
    return 1;
  } catch (const hsh::Error& e) {
    std::printf("consumer_io: missing file -> %s\n", e.what());
  }
  return same ? 0 : 1;
}
