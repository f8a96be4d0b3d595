// Error tiers (hsh/error.h): a violated precondition is not a data error, so
// a graceful `catch (const hsh::Error&)` cannot swallow a bug.
#include "hsh/error.h"

#include <gtest/gtest.h>

#include <string>

namespace hsh {
namespace {

int Checked(int order) {
  HSH_CHECK(order >= 0, "order must be >= 0");
  return order;
}

TEST(Error, PreconditionFailureIsNotCaughtAsADataError) {
  bool as_data_error = false, as_precondition = false;
  try {
    try {
      Checked(-1);
    } catch (const Error&) {
      as_data_error = true;
    }
  } catch (const PreconditionError& e) {
    as_precondition = true;
    const std::string what = e.what();
    EXPECT_NE(what.find("order must be >= 0"), std::string::npos) << what;
    EXPECT_NE(what.find("order >= 0"), std::string::npos) << what;  // the condition
  }
  EXPECT_FALSE(as_data_error);
  EXPECT_TRUE(as_precondition);
  EXPECT_EQ(Checked(3), 3);
}

TEST(Error, TiersAreSeparateStandardExceptions) {
  // main() catches PreconditionError as a logic error ("internal error") and
  // Error as a runtime error; neither is the other.
  EXPECT_THROW(throw PreconditionError("x"), std::logic_error);
  EXPECT_THROW(throw Error("x"), std::runtime_error);
  bool crossed = false;
  try {
    throw Error("data");
  } catch (const PreconditionError&) {
    crossed = true;
  } catch (const Error&) {
  }
  EXPECT_FALSE(crossed);
}

}  // namespace
}  // namespace hsh
