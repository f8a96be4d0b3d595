// Private: the parts of the model file (CONVENTIONS.md section 6) that a
// file holding many models of one basis (texel_models.cpp) shares with it:
// the root attributes (basis, order, target, channels, lambda, solver and
// Model::numbers / Model::strings) and /model/index.
#pragma once

#include <string>

#include "internal/hdf5_util.h"
#include "hshfit/model.h"

namespace hshfit {

// Throws "<path>: ..." when an attribute name is reserved or used twice, or
// the index does not belong to the family and order.
void CheckModelAttributes(const std::string& path, const Model& m);
// Writes format = `format`, format_version = `version`, the root attributes
// and /model/index (creating /model).
void WriteModelAttributes(h5::File& f, const Model& m, const std::string& format, int version);

// The root attributes (not the format, which the caller checks) and the
// index; each throws naming the file and the attribute or dataset.
void ReadModelAttributes(const h5::File& f, Model* m);
void ReadModelIndex(const h5::File& f, Model* m);
// Throws naming /model/index when it does not fit the family and order.
void CheckModelIndex(const h5::File& f, const Model& m);

}  // namespace hshfit
