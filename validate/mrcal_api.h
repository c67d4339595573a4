// libmrcal's C API for C++: mrcal.h has no extern "C" guard of its own.
#pragma once
extern "C" {
#include <mrcal/mrcal.h>
}
