// The MERL BRDF database binary format (Matusik et al. 2003, ".binary"):
// header three int32 (90, 90, 180) = the numbers of theta_h, theta_d and
// phi_d cells, then three float64 planes R, G, B of 90 * 90 * 180 values,
// cell (i, j, k) at i * 90 * 180 + j * 180 + k (little-endian, as the
// reference reader on x86). A stored value times the channel scale
// (R 1 / 1500, G 1.15 / 1500, B 1.66 / 1500) is the BRDF in sr^-1; negative
// values mark invalid (unmeasured) cells.
//
// Cells, in Rusinkiewicz coordinates (CONVENTIONS 3) with phi_h = 0:
//   theta_h index i = floor(sqrt(theta_h / (pi/2)) * 90)  (denser near 0),
//   theta_d index j = floor(theta_d / (pi/2) * 90),
//   phi_d index   k = floor(phi_d / pi * 180), phi_d folded into [0, pi)
//                     (phi_d + pi is the reciprocal configuration).
// Cell centres: theta_h = (pi/2) ((i + 1/2) / 90)^2, theta_d = (j + 1/2)
// (pi/2) / 90, phi_d = (k + 1/2) pi / 180. Cells whose centre puts u_i or u_o
// below the horizon hold no direction pair and are always invalid.
#pragma once

#include <array>
#include <functional>
#include <string>

#include "hsh/direction.h"
#include "hsh/halfdiff.h"
#include "hshfit/measurements.h"

namespace hshfit {

constexpr int kMerlThetaH = 90, kMerlThetaD = 90, kMerlPhiD = 180;
constexpr int kMerlCells = kMerlThetaH * kMerlThetaD * kMerlPhiD;
// stored value * scale = BRDF (R, G, B).
constexpr double kMerlScale[3] = {1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0};

// Reads the valid cells (all three channels >= 0, centre above the horizon)
// as measurements at the cell centres, channels "R", "G", "B", in file
// order. Throws hsh::Error naming the file on a wrong header, a size that
// does not match, non-finite values or no valid cell.
Measurements ReadMerl(const std::string& path);

// The centre geometry of every cell that maps to two directions above the
// horizon, in file order, and (when `cells` is given) each one's cell number
// i * 90 * 180 + j * 180 + k.
hsh::DirectionPairs MerlCellCentres(std::vector<int>* cells = nullptr);

// The angles of cell i * 90 * 180 + j * 180 + k at fraction `at` of its
// extent in each index: theta_h = (pi/2) ((i + at) / 90)^2, theta_d = (j + at)
// (pi/2) / 90, phi_d = (k + at) pi / 180, phi_h = 0. at = 0.5: the centre;
// at = 0: the start, where MERL's reader's floor index begins the cell.
hsh::HalfDiff MerlCellAngles(int cell, double at);

// The cell number of a direction pair (MERL's index functions).
int MerlCell(const hsh::Direction& in, const hsh::Direction& out);

// BRDF (R, G, B) at a direction pair, sr^-1.
using MerlFunction = std::function<std::array<double, 3>(const hsh::Direction& in,
                                                         const hsh::Direction& out)>;

// Writes `f` evaluated at every valid cell centre (other cells -1),
// atomically. Throws if `f` returns a negative or non-finite value.
void WriteMerl(const std::string& path, const MerlFunction& f);

// Writes a whole table of BRDF values (sr^-1): planes R, G, B of kMerlCells
// values each in cell order, stored divided by kMerlScale, atomically. Throws
// on a wrong size or a non-finite value (negative values are stored as given:
// MERL's mark of an invalid cell).
void WriteMerlTable(const std::string& path, const std::vector<double>& brdf);

// Writes measurements with channels R, G, B (BRDF values, see
// Measurements::BrdfValues): each sample fills the cell containing its
// geometry, cells without a sample are -1. Throws if two samples share a
// cell or a value is negative.
void WriteMerl(const std::string& path, const Measurements& m);

}  // namespace hshfit
