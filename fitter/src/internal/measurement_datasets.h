// Private: writes the measurement-file content (CONVENTIONS.md section 6:
// root attributes and /samples) into an open HDF5 file, so that files that
// extend the format (texel_set.cpp: a spatially varying set adds /texels)
// write the same datasets inside one atomic write. `m` must be validated.
#pragma once

#include "internal/hdf5_util.h"
#include "hshfit/measurements.h"

namespace hshfit {

void WriteMeasurementDatasets(h5::File& f, const Measurements& m);

}  // namespace hshfit
