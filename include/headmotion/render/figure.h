// headmotion render: the image formats figures are written in (PNG and SVG, drawn with
// cairo). The drawing itself stays inside the library: no public header exposes cairo.
//
//   Result<render::ImageFormat> format = render::ImageFormatFromPath("figure.svg");
#pragma once

#include <string>

#include "headmotion/core/result.h"

namespace headmotion::render {

enum class ImageFormat { kPng, kSvg };

// From the file extension (.png or .svg, any case); kInvalidArgument otherwise.
Result<ImageFormat> ImageFormatFromPath(const std::string& path);

}  // namespace headmotion::render
