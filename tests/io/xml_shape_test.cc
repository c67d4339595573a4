#include <catch2/catch.hpp>

#include <string>

#include "core/error.h"
#include "core/io/calibration_yaml.h"
#include "core/io/xml_shape.h"

using namespace decal;

TEST_CASE("an XML text that ends after an attribute's '=' is refused before OpenCV parses it", "[xml]") {
  // OpenCV 4.6's XML parser dereferences a null pointer on these (found by fuzzing)
  for (const std::string cut : {"<?xml version=", "<?xml version=\"1.0\"?>\n<opencv_storage>\n<a type_id= \n\n"}) {
    INFO(cut);
    CHECK_THROWS_WITH(parse_calibration_yaml(cut, "x.xml"),
                      Catch::Contains("x.xml:") && Catch::Contains("ends after an attribute's '='"));
  }
  CHECK_NOTHROW(refuse_truncated_xml("<?xml version=\"1.0\"?>\n<opencv_storage><a>1</a></opencv_storage>\n", "y"));
  CHECK_NOTHROW(refuse_truncated_xml("%YAML:1.0\na: \"=\"\nb: =\n", "y"));  // not XML
}
