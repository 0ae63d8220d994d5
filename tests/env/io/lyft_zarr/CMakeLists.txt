imapsim_test(lyft_zarr_test
  SOURCES lyft_zarr_test.cc
  DEPS imapsim_lyft_zarr)

# Through the scenario loader's format registry.
imapsim_test(lyft_zarr_registry_test
  SOURCES lyft_zarr_registry_test.cc
  DEPS imapsim_lyft_zarr imapsim_io)
