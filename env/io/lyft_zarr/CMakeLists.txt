# Lyft Level 5 (l5kit zarr v2) reader. blosc (Debian libblosc-dev) and nlohmann-json stay inside
# zarr_array.cc / lyft_zarr.cc.
pkg_check_modules(BLOSC REQUIRED IMPORTED_TARGET GLOBAL blosc)

imapsim_library(imapsim_lyft_zarr
  SOURCES zarr_array.cc lyft_zarr.cc
  PUBLIC_DEPS imapsim_env_core
  PRIVATE_DEPS PkgConfig::BLOSC nlohmann_json::nlohmann_json)
