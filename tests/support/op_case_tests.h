// Turns rows of the op-case table (benchmarks/op_cases.h) into Catch2 test cases: one TEST_CASE per
// row that runs in a mode, named "<prefix><row name>", so ctest lists, runs and reports each row on
// its own. Call it from a namespace-scope initialiser, like a TEST_CASE registers itself:
//
//   const int registered = register_op_case_tests(opcases::kGradcheck, "gradcheck ", "[gradcheck]", run);
#pragma once
#include <catch2/catch.hpp>
#include <string>

#include "benchmarks/op_cases.h"

namespace choreo::test {

using RunOpCase = void (*)(const opcases::OpCase&);

class OpCaseInvoker : public Catch::ITestInvoker {
 public:
  OpCaseInvoker(RunOpCase run, size_t row) : run_(run), row_(row) {}
  void invoke() const override { run_(opcases::op_cases()[row_]); }

 private:
  RunOpCase run_;
  size_t row_;
};

// Returns how many test cases it registered.
inline int register_op_case_tests(opcases::Mode mode, const std::string& prefix, const char* tags, RunOpCase run) {
  const std::vector<opcases::OpCase>& rows = opcases::op_cases();
  int n = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (!(rows[i].modes & mode)) continue;
    const std::string name = prefix + rows[i].name;  // Catch copies it
    Catch::AutoReg(new OpCaseInvoker(run, i), CATCH_INTERNAL_LINEINFO, Catch::StringRef(),
                   Catch::NameAndTags{name, tags});
    ++n;
  }
  return n;
}

}  // namespace choreo::test
