// The message of an error a test expects: error_of([&] { ...; }) runs the body and returns what()
// of the exception it throws, failing the test if it throws nothing.
#pragma once
#include <catch2/catch.hpp>

#include <exception>
#include <string>

namespace choreo::test {

template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  FAIL("no error was raised");
  return "";
}

}  // namespace choreo::test
