// Runs one imputer on arrays written by a python cross-check, so the check can compare with
// scikit-learn on the same input. Input file (model-file layout, any numeric dtype): fit_actions,
// fit_mask, actions, mask (1 = observed). Output file: `imputed`, plus attribute `rounds` for MICE.
#include <CLI/CLI.hpp>
#include <iostream>

#include "corimp/data/error.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/impute/mice_imputer.h"

int main(int argc, char** argv) {
  CLI::App app{"Fit an imputer on fit_actions/fit_mask and impute actions/mask"};
  std::string method, input, output, model;
  app.add_option("--method", method, "an imputer method, e.g. mice | knn")->required();
  app.add_option("--input", input, "HDF5 file with fit_actions, fit_mask, actions, mask")->required();
  app.add_option("--output", output, "HDF5 file to write `imputed` to")->required();
  app.add_option("--reload-via", model, "save the fitted model to this file and impute with the reloaded one");
  CLI11_PARSE(app, argc, argv);
  try {
    const corimp::ModelState data = corimp::readModelFile(input);
    const auto toMask = [](const corimp::MatrixF& values) { return corimp::ActionMask(values.cast<std::uint8_t>()); };
    std::unique_ptr<corimp::Imputer> imputer = corimp::makeImputer(method);
    imputer->fit(data.array("fit_actions"), toMask(data.array("fit_mask")), corimp::MatrixF());
    if (!model.empty()) {
      corimp::saveImputer(*imputer, model);
      imputer = corimp::loadImputer(model);
    }
    corimp::ModelState result;
    result.arrays["imputed"] = imputer->impute(data.array("actions"), toMask(data.array("mask")), corimp::MatrixF());
    if (const auto* mice = dynamic_cast<const corimp::MiceImputer*>(imputer.get())) {
      result.attributes["rounds"] = std::to_string(mice->rounds());
    }
    corimp::writeModelFile(output, result);
  } catch (const corimp::Error& e) {
    std::cerr << "imputer_check_runner: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
