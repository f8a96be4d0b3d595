// The SCATMECH ZernikeExpansion reader on small generated files: parsing,
// wavelength powers, the conversion to the orthonormal zernike-iso basis.
#include "hsh/scatmech.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hsh/error.h"

namespace hsh {
namespace {

// Sums of a few terms of size O(1) evaluated two ways (SCATMECH formula vs
// the orthonormal basis through the converted coefficients): rounding only.
constexpr double kEvalTol = 1e-13;

std::string ExpectParseError(const std::string& text, const std::string& part) {
  try {
    ParseScatmechZernike(text, "z.csv", 0.5);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error for: " << text;
  return "";
}

TEST(Scatmech, EvaluatesTheSumOfSupportedTerms) {
  const std::string text =
      "i,j,n,m,k,l,p,a\n"
      "1, 1, 0, 0, 0, 0, 0, 2.0\n"
      "1, 1, 2, 0, 0, 0, 0, 0.25\n"
      "1, 1, 0, 2, 0, 0, 0, -0.5\n"   // smaller order first: D = 4, norm^2 1/2
      "1, 1, 3, 1, 1, 1, 1, 0.4\n"    // times lambda^1
      "1, 1, 3, 1, 1, 1, 0, 0.1\n"    // same function, p = 0: summed
      "1, 1, 2, 2, 2, 2, 0, 0.3\n"
      "1, 2, 4, 4, 4, 2, 0, 9.0\n"    // polarised: ignored
      "\n";
  const double lambda = 0.6;
  const ZernikeExpansion e = ParseScatmechZernike(text, "z.csv", lambda);
  EXPECT_EQ(e.order, 3);
  EXPECT_EQ(static_cast<int>(e.index.size()), e.basis->size());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < 50; ++k) {
    const Direction in{std::acos(u(rng)), 2 * kPi * u(rng)}, out{std::acos(u(rng)), 2 * kPi * u(rng)};
    const double want = 2.0 * ScatmechZernike(0, 0, 0, in, out) + 0.25 * ScatmechZernike(2, 0, 0, in, out) -
                        0.5 * ScatmechZernike(0, 2, 0, in, out) +
                        (0.4 * lambda + 0.1) * ScatmechZernike(3, 1, 1, in, out) +
                        0.3 * ScatmechZernike(2, 2, 2, in, out);
    EXPECT_NEAR(e.Evaluate(in, out), want, kEvalTol) << "pair " << k;
  }
}

TEST(Scatmech, ConversionFactorsFollowTheNormalisation) {
  // Larger order first: S is orthonormal, the factor is 1; smaller order
  // first with n = 0: D = 4 gives norm^2 1/2, the factor is 1/sqrt(2).
  const auto a = ParseScatmechZernike("1,1,2,0,0,0,0,1\n", "a", 1.0);
  const auto b = ParseScatmechZernike("1,1,0,2,0,0,0,1\n", "b", 1.0);
  int j = 0;
  while (!(a.index[j] == BasisIndex{0, 0, 2, 0})) ++j;
  // Ratios of two evaluations of the same function: ~1e-15.
  EXPECT_NEAR(a.coefficients[j], 1.0, 1e-13);
  EXPECT_NEAR(b.coefficients[j], std::sqrt(0.5), 1e-13);
  EXPECT_EQ((a.coefficients.array() != 0).count(), 1);
}

TEST(Scatmech, MalformedRowsAreReported) {
  ExpectParseError("1,1,2,2,0,2,0,1\n", "z.csv:1: unpolarised term with azimuthal orders 0 != 2");
  ExpectParseError("1,1,2,1,1,1,0,1\n", "z.csv:1: orders (2, 1, 1) name no Zernike function");
  ExpectParseError("1,1,2,0,0,0,0\n", "z.csv:1: 7 fields");
  ExpectParseError("1,1,0,0,0,0,0,1\n1,1,x,0,0,0,0,1\n", "z.csv:2: a field is not a number");
  ExpectParseError("1,1,0.5,0,0,0,0,1\n", "z.csv:1: field 3 must be an integer");
  ExpectParseError("1,1,0,0,0,0,0,nan\n", "coefficient is not finite");
  ExpectParseError("1,2,0,0,0,0,0,1\n", "no unpolarised");
  ExpectParseError("", "no unpolarised");
  EXPECT_THROW(ReadScatmechZernike("/nonexistent.csv", 0.5), Error);
  EXPECT_THROW(ParseScatmechZernike("1,1,0,0,0,0,0,1\n", "z", -1.0), Error);
}

}  // namespace
}  // namespace hsh
