// The page `scrim serve` hands a browser: HTML, style and script in one string, nothing fetched
// from anywhere else (it works offline, and the Content-Security-Policy forbids anything else).
#pragma once

namespace scrim::app {

extern const char* const kServePage;

}  // namespace scrim::app
