imapsim_test(lyft_zarr_test
  SOURCES lyft_zarr_test.cc
  DEPS imapsim_lyft_zarr)
