/* Built against the installed scrim.h, linked with the installed library (shared: through its
 * SONAME; static: libscrim.a alone with what scrim.pc lists): the header's ABI and version match
 * the library's, a call before MPI_Init returns SCRIM_ERROR_MPI instead of aborting, and one
 * frame renders. Prints "abi ok" on success. */
#include <scrim.h>

#include <stdio.h>
#include <string.h>

int main(int argc, char** argv) {
  scrim_renderer* r = NULL;
  if (scrim_abi_version() != SCRIM_ABI_VERSION) {
    fprintf(stderr, "abi_check: the library's ABI is %d, the header's %d\n", scrim_abi_version(), SCRIM_ABI_VERSION);
    return 1;
  }
  char version[32];
  snprintf(version, sizeof version, "%d.%d.%d", SCRIM_VERSION_MAJOR, SCRIM_VERSION_MINOR, SCRIM_VERSION_PATCH);
  if (strcmp(version, scrim_version()) != 0) {
    fprintf(stderr, "abi_check: the library is %s, the header %s\n", scrim_version(), version);
    return 1;
  }
  if (scrim_create(MPI_COMM_WORLD, &r) != SCRIM_ERROR_MPI || r != NULL || strstr(scrim_last_error(), "MPI_Init") == NULL) {
    fprintf(stderr, "abi_check: scrim_create before MPI_Init: %s\n", scrim_last_error());
    return 1;
  }
  MPI_Init(&argc, &argv);
  const int64_t dims[3] = {8, 8, 8}, offset[3] = {0, 0, 0};
  float voxels[512];
  for (int i = 0; i < 512; ++i) voxels[i] = (float)(i % 8) / 7.0f;
  float image[16 * 16 * 4];
  int ok = scrim_create(MPI_COMM_WORLD, &r) == SCRIM_OK && scrim_set_grid(r, dims, NULL, NULL) == SCRIM_OK &&
           scrim_add_block(r, voxels, SCRIM_FLOAT32, offset, dims) == SCRIM_OK && scrim_set_image_size(r, 16, 16) == SCRIM_OK &&
           scrim_render(r, image, sizeof image / sizeof image[0]) == SCRIM_OK;
  if (!ok) fprintf(stderr, "abi_check: %s\n", scrim_last_error());
  float alpha = 0;
  for (int i = 3; i < 16 * 16 * 4; i += 4) alpha = image[i] > alpha ? image[i] : alpha;
  scrim_destroy(r);
  MPI_Finalize();
  if (!ok || alpha <= 0.01f) {
    fprintf(stderr, "abi_check: the frame is empty (alpha %g)\n", alpha);
    return 1;
  }
  printf("abi ok\n");
  return 0;
}
