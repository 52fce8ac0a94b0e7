// The bad-input matrix (docs/bad_input.md): one test per row. Each row is a command that gets
// bad input; the test checks the guarantee of every row — the exit status, the exact message the
// user sees, no hang (a timeout), no output file, the inputs unchanged — and that the row and its
// message are in the documented table, so that the table and the behaviour cannot drift apart.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace scrim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct Row {
  std::string name;     // the row's first column in docs/bad_input.md
  std::string script;   // shell command; $SCRIM is the executable, $D a scratch directory, $DATA data/
  std::string message;  // what the user sees (a substring of the output)
  int ranks = 1;        // > 1: under mpirun
  int exit_code = 1;    // 0 for the rows that render (with a warning)
};

const std::vector<Row>& rows() {
  static const std::vector<Row> r = {
      {"truncated raw file", "$SCRIM render $D/short.raw --dims 66,66,66 --type uint8 -o $D/out.png",
       "holds 1000 bytes of voxel data, 66×66×66 uint8 needs 287496; the file is truncated, or the sizes or type are wrong"},
      {"truncated NRRD data", "$SCRIM render $D/short.nrrd -o $D/out.png",
       "holds 5000 bytes of voxel data, 66×66×66 uint8 needs 287496; the file is truncated"},
      {"oversized raw file", "$SCRIM render $D/big.raw --dims 66,66,66 --type uint8 -o $D/out.png",
       "the file is larger than the sizes and type say: check them (or skip a header with --header-skip"},
      {"truncated VTI", "$SCRIM render $D/short.vti -o $D/out.png", "the file ends inside the <ImageData> tag: it is truncated"},
      {"HDF5 dataset that does not exist", "$SCRIM render $D/f.h5:/no/such -o $D/out.png", "/no/such"},
      {"wrong voxel type", "$SCRIM render $D/short.raw --dims 10,10,10 --type bogus -o $D/out.png",
       "--type: unknown voxel type 'bogus'; use one of uint8, int8, uint16, int16, uint32, int32, float32, float64"},
      {"NaN and Inf voxels", "$SCRIM render $D/nan.raw --dims 8,8,8 --type float32 -o $D/out.png",
       "holds 2 NaN/Inf voxels; they are rendered as the value 0 (choose another with --nan-value V)", 1, 0},
      {"zero volume size", "$SCRIM render $D/short.raw --dims 0,10,10 --type uint8 -o $D/out.png",
       "size 0,10,10 has a zero or negative axis; every size must be at least 1"},
      {"zero image size", "$SCRIM render synthetic:box:16 --size 0x10 -o $D/out.png",
       "--size '0x10': width and height must be between 1 and 65536"},
      {"volume too large for memory", "$SCRIM render synthetic:sphere:30000 -o $D/out.png",
       "a 30000×30000×30000 float32 volume needs 98 TiB of memory, but only"},
      {"image too large for memory", "$SCRIM render synthetic:box:16 --size 65536x65536 -o $D/out.npy",
       "a 65536×65536 image (a partial and a final RGBA float32 buffer) needs 128 GiB of memory, but only"},
      {"a directory as the volume", "$SCRIM render $D -o $D/out.png", "is a directory; give a volume file inside it"},
      // As root, as a user without rights; outside MPI (env -i), since another user cannot join the
      // launcher's session.
      {"unreadable volume file",
       "chmod 755 $D; chmod 000 $D/locked.raw; if [ $(id -u) = 0 ]; then run='setpriv --reuid=65534 --regid=65534 --clear-groups'; fi; "
       "env -i $run $SCRIM render $D/locked.raw --dims 66,66,66 --type uint8 -o /tmp/scrim-unreadable-$$.png",
       "Permission denied"},
      {"a FIFO as the volume", "mkfifo $D/pipe.raw; $SCRIM render $D/pipe.raw --dims 4,4,4 --type uint8 -o $D/out.png",
       "holds 0 bytes of voxel data"},
      {"output directory missing", "$SCRIM render synthetic:box:16 -o $D/missing/out.png",
       "directory '$D/missing' does not exist; create it first or choose another output path"},
      {"output equal to an input", "$SCRIM render $D/vol.npy --dims 66,66,66 --type uint8 -o $D/vol.npy",
       "is the input file '$D/vol.npy'; scrim never overwrites its inputs, choose another output path"},
      {"timings file equal to the output", "$SCRIM render synthetic:box:16 -o $D/out.png --timings $D/out.png",
       "--timings and --output name the same file; choose two different paths"},
      {"unknown output format", "$SCRIM render synthetic:box:16 -o $D/out.tiff",
       "unknown image extension; use .png (8-bit) or .npy (float32 RGBA)"},
      {"eye at the look-at point", "$SCRIM render synthetic:box:16 --eye 7.5,7.5,7.5 --at 7.5,7.5,7.5 -o $D/out.png",
       "camera eye (7.5,7.5,7.5) equals the look-at point; move --eye or --at apart"},
      {"up parallel to the view", "$SCRIM render synthetic:box:16 --eye 7.5,30,7.5 --at 7.5,7.5,7.5 --up 0,1,0 -o $D/out.png",
       "camera up vector (0,1,0) is parallel to the view direction (0,-1,0); choose another --up"},
      {"non-finite camera value", "$SCRIM render synthetic:box:16 --azimuth nan -o $D/out.png",
       "--azimuth nan must be a finite angle in degrees"},
      {"empty transfer function", "$SCRIM render synthetic:box:16 --tf $D/empty.json -o $D/out.png",
       "has no colour points; give at least one (\"RGBPoints\": [x, r, g, b, ...])"},
      {"bad transfer-function range", "$SCRIM render synthetic:box:16 --range 5,1 -o $D/out.png",
       "--range 5,1 must be two finite values with lo < hi"},
      {"bad sample step", "$SCRIM render synthetic:box:16 --step 0 -o $D/out.png",
       "--step 0 must be a positive sample distance (in voxels, e.g. 0.5)"},
      {"unknown compositor", "$SCRIM render synthetic:box:16 --compositor fastest -o $D/out.png",
       "unknown compositor 'fastest'; choose one of serial-direct-send"},
      {"unknown option", "$SCRIM render synthetic:box:16 --fastest -o $D/out.png",
       "The following argument was not expected: --fastest", 1, 2},
      {"ranks given other image sizes",
       "if [ $OMPI_COMM_WORLD_RANK = 1 ]; then s=64x64; else s=48x48; fi; exec $SCRIM render synthetic:box:20 --size $s -o "
       "$D/out.png",
       "rank 1: this rank was given other parameters than rank 0", 2},
      {"more ranks than the volume can be split into", "exec $SCRIM render synthetic:box:2 -o $D/out.png",
       "cannot split the 2×2×2 volume into 3 bricks", 3},
      {"an unreadable brick on one rank",
       "if [ $OMPI_COMM_WORLD_RANK = 1 ]; then v=$D/short.raw; else v=$DATA/neghip/neghip.raw; fi; exec $SCRIM render $v "
       "--dims 66,66,66 --type uint8 -o $D/out.png",
       "rank 1: '$D/short.raw' holds 1000 bytes of voxel data", 3},
      // Issue 33 and what followed from it.
      {"too many threads", "$SCRIM render synthetic:sphere:16 --size 16x16 --threads 65536 -o $D/out.png", "--threads 65536 is more than the "},
      {"OMP_NUM_THREADS too large", "OMP_NUM_THREADS=65536 $SCRIM render synthetic:sphere:16 --size 16x16 -o $D/out.png", "OMP_NUM_THREADS=65536 is more than the "},
      {"too many lens samples", "$SCRIM render synthetic:sphere:16 --size 8x8 --dof-reference 2000000000 -o $D/out.png", "--dof-reference 2000000000 is more than 4096 lens samples: each is a whole render of the volume"},
      {"composite-bench dump directory missing", "exec $SCRIM composite-bench --size 32x32 --source render:synthetic:sphere:16 --compositors tod-tree --frames 1 --dump $D/missing", "rank 0: --dump '$D/missing' is not a directory; create it first", 3, 1},
      {"composite-bench brick unreadable on one rank", "if [ $OMPI_COMM_WORLD_RANK = 1 ]; then v=$D/short.nrrd; else v=$DATA/neghip/neghip.nhdr; fi; exec $SCRIM composite-bench --size 32x32 --source render:$v --compositors tod-tree --frames 1", "rank 1: '$D/short.nrrd' holds 5000 bytes of voxel data", 3, 1},
      {"timings file equal to the params file", "$SCRIM render synthetic:box:16 --size 16x16 --params $D/params.json --timings $D/params.json -o $D/out.png", "--timings '$D/params.json' is the input file '$D/params.json'; scrim never overwrites its inputs"},
      {"trace file equal to the params file", "$SCRIM render synthetic:box:16 --size 16x16 --params $D/params.json --trace $D/params.json -o $D/out.png", "--trace '$D/params.json' is the input file '$D/params.json'; scrim never overwrites its inputs"},
      {"composite-bench JSON equal to the params file", "$SCRIM composite-bench --size 16x16 --compositors radix-k --frames 1 --params $D/params.json --json $D/params.json", "--json '$D/params.json' is the input file '$D/params.json'; scrim never overwrites its inputs"},
      {"timings file equal to the scene file", "$SCRIM render --scene $D/scene.json --size 16x16 --timings $D/scene.json -o $D/out.png", "--timings '$D/scene.json' is the input file '$D/scene.json'"},
      {"timings file equal to a preset file picked by name", "$SCRIM render synthetic:box:16 --size 16x16 --tf $D/single.json:Only --timings $D/single.json -o $D/out.png", "--timings '$D/single.json' is the input file '$D/single.json'"},
      {"trace file equal to the output", "$SCRIM render synthetic:box:16 --size 16x16 -o $D/out.png --trace $D/out.png", "--trace and --output name the same file; choose two different paths"},
      {"composite-bench dump into the dump it reads", "mkdir $D/dump && $SCRIM composite-bench --size 16x16 --compositors radix-k --frames 1 --dump $D/dump >/dev/null && exec $SCRIM composite-bench --size 16x16 --compositors radix-k --frames 1 --source dump:$D/dump --dump $D/dump", "--dump '$D/dump' is the --source dump:$D/dump directory that this run reads; choose another directory"},
      {"composite-bench dump of another size", "mkdir $D/dump && $SCRIM composite-bench --size 16x16 --compositors radix-k --frames 1 --dump $D/dump >/dev/null && exec $SCRIM composite-bench --size 32x32 --compositors radix-k --frames 1 --source dump:$D/dump", "dump '$D/dump' holds 16x16 images; run with --size 16x16"},
      {"timings directory missing", "$SCRIM render synthetic:box:16 --size 16x16 -o $D/out.png --timings $D/missing/t.json", "cannot write '$D/missing/t.json': directory '$D/missing' does not exist"},
      {"trace directory missing", "$SCRIM render synthetic:box:16 --size 16x16 -o $D/out.png --trace $D/missing/t.json", "cannot write '$D/missing/t.json': directory '$D/missing' does not exist"},
      {"timings that do not fit the disk", "ulimit -f 1; $SCRIM render synthetic:box:16 --size 16x16 -o $D/out.png --timings $D/t.json", "writing '$D/t.json' failed: File too large"},
      {"a file-size limit", "ulimit -f 1; $SCRIM render synthetic:box:16 --size 64x64 -o $D/out.npy", "writing '$D/out.npy' failed: File too large"},
      {"a sweep killed by SIGTERM", "$SCRIM sweep synthetic:sphere:32 --size 96x96 --frames 10000 -o $D/frames > /dev/null 2>&1 & pid=$!; sleep 2; kill -TERM $pid; wait $pid; echo \"status=$? frames=$(ls -d $D/frames 2>/dev/null | wc -l)\"", "status=143 frames=0", 1, 0},
      {"a volume of one voxel", "$SCRIM render synthetic:sphere:1 --size 16x16 -o $D/out.png", "volume 'synthetic:sphere:1' is 1×1×1 voxels: the ray caster needs at least 2 along every axis"},
      {"a volume one voxel thick", "$SCRIM render $D/slab.raw --dims 8,8,1 --type uint8 --size 16x16 -o $D/out.png", "volume '$D/slab.raw' is 8×8×1 voxels: the ray caster needs at least 2 along every axis"},
      {"a volume one voxel thick on three ranks", "exec $SCRIM render $D/slab.raw --dims 8,8,1 --type uint8 --size 16x16 -o $D/out.png", "rank 0: volume '$D/slab.raw' is 8×8×1 voxels: the ray caster needs at least 2", 3, 1},
      {"camera too far for float32", "$SCRIM render synthetic:sphere:16 --size 16x16 --fov 1e-6 -o $D/out.png", "float32 sample positions would count past 2^24 steps, where float32 stops counting exactly; bring the orbiting eye closer: a larger --zoom (it is 1) or a wider --fov (it is 1e-06)"},
      {"pixel rays closer than float32 tells apart", "$SCRIM render synthetic:sphere:16 --size 16x16 --eye 7.5,7.5,40 --at 7.5,7.5,7.5 --fov 1e-6 -o $D/out.png", "--fov 1e-06 over 16 pixels puts neighbouring pixels' rays 1.09083e-09 radians apart, closer than the ray caster's float32 directions tell apart"},
      {"spacing too small", "$SCRIM render $D/short.raw --dims 10,10,10 --type uint8 --spacing 1e-300,1e-300,1e-300 --size 16x16 -o $D/out.png", "scrim needs world coordinates within ±1e150 and a spacing of at least 1e-150, where the camera's double arithmetic (squares of distances) holds; give --spacing in other units"},
      {"spacing too large", "$SCRIM render $D/short.raw --dims 10,10,10 --type uint8 --spacing 1e308,1e308,1e308 --size 16x16 -o $D/out.png", "put its corners at (0,0,0) and (inf,inf,inf); scrim needs world coordinates within ±1e150"},
      {"spacing too uneven for the sample lattice", "$SCRIM render $D/short.raw --dims 10,10,10 --type uint8 --spacing 1e-7,1,1 --size 16x16 -o $D/out.png", "sample steps long (--step 0.5 × its smallest spacing 1e-07; spacing (1e-07,1,1)): the ray caster's float32 lattice counts steps exactly only up to 2^24"},
      {"range beyond float32", "$SCRIM render synthetic:box:16 --size 16x16 --range -1e308,1e308 -o $D/out.png", "--range -1e+308,1e+308: values beyond ±3.4e38 do not fit float32"},
      {"range too narrow for float32", "$SCRIM render synthetic:box:16 --size 16x16 --range 0,1e-40 -o $D/out.png", "--range 0,1e-40: the span hi − lo is too narrow for float32"},
      {"transfer-function colour outside 0..1", "$SCRIM render synthetic:box:16 --size 16x16 --tf $D/bright.json -o $D/out.png", "colour point 0 (x 0, r -5, g 0, b 0) has a component outside [0, 1]"},
      {"shading brighter than opacity allows", "$SCRIM render synthetic:box:16 --size 16x16 --shade --diffuse 7 -o $D/out.png", "--ambient 0.1 + --diffuse 7 + --specular 0.2 = 7.3 exceeds 1: a lit sample would be brighter than its opacity allows"},
      {"NRRD magic of an unknown version", "$SCRIM render $D/version.nrrd --size 16x16 -o $D/out.png", "the magic 'NRRD0009' is not a NRRD version scrim reads; it must be one of NRRD0001..NRRD0005"},
      {"NRRD of vectors", "$SCRIM render $D/vectors.nrrd --size 16x16 -o $D/out.png", "axis 0 has kind '3-vector', not a spatial axis (domain or space): the data is not a scalar 3-D volume"},
      {"NRRD kinds of the wrong count", "$SCRIM render $D/kinds.nrrd --size 16x16 -o $D/out.png", "'kinds:' gives 2 kinds for 3 axes; give one per axis"},
      {"a preset name the file lacks", "$SCRIM render synthetic:box:16 --size 16x16 --tf $D/single.json:Nope -o $D/out.png", "holds one preset, named 'Only', not 'Nope'"},
      {"negative threads in a scene", "$SCRIM render --scene $D/threads.json --size 16x16 -o $D/out.png", "--threads -3 must be 0 (all) or more"},
      {"composite-bench with no compositor", "$SCRIM composite-bench --size 16x16 --compositors '' --frames 1", "--compositors '' names no compositor; give names or all"},
      {"NRRD ascii word", "$SCRIM render $D/word.nrrd --size 16x16 -o $D/out.png", "ascii value four (number 3) is not a number"},
      {"NRRD ascii value beyond the type", "$SCRIM render $D/huge.nrrd --size 16x16 -o $D/out.png", "ascii value 1e999 (number 3) is beyond the range of the header's type float32"},
      {"NUL byte in a NRRD header", "$SCRIM render $D/nul.nrrd --size 16x16 -o $D/out.png", "holds a NUL byte: the header is damaged, or binary data begins before the blank line that ends it"},
      {"byte skip past the end", "$SCRIM render $D/skip.nrrd --size 16x16 -o $D/out.png", "'$D/skip.nrrd' is 85 bytes long, and 'byte skip:' 100 skips to byte 177, past its end, before any voxel data"},
      {"line skip past the end", "$SCRIM render $D/lines.nrrd --size 16x16 -o $D/out.png", "'line skip: 5' skips past the end of '$D/lines.nrrd'"},
      {"header skip past the end", "$SCRIM render $D/short.raw --dims 10,10,10 --type uint8 --header-skip 5000 --size 16x16 -o $D/out.png", "'$D/short.raw' is 1000 bytes long, and --header-skip 5000 skips to byte 5000, past its end"},
      {"header skip beyond int64", "$SCRIM render $D/short.raw --dims 10,10,10 --type uint8 --header-skip 99999999999999999999 --size 16x16 -o $D/out.png", "--header-skip: '99999999999999999999' is too large"},
      {"truncated HDF5 file", "$SCRIM render $D/t.h5:/d --size 16x16 -o $D/out.png", "HDF5 file '$D/t.h5' is truncated (HDF5: truncated file: eof = 2000"},
      {"zoom too large", "$SCRIM render synthetic:box:16 --size 16x16 --zoom 1e308 -o $D/out.png", "--zoom 1e+308 puts the orbiting eye 5.0191e-307 world units from the volume centre, too close to tell apart from it"},
      {"zoom too small", "$SCRIM render synthetic:box:16 --size 16x16 --zoom 1e-300 -o $D/out.png", "--zoom 1e-300 and --fov 30 put the orbiting eye 5.0191e+301 world units from the volume centre, beyond what the camera's double arithmetic holds"},
      {"up vector of huge components", "$SCRIM render synthetic:box:16 --size 16x16 --up 1e308,1e308,0 -o $D/out.png", "wrote $D/out.png (16x16)", 1, 0},
      {"aperture far too large", "$SCRIM render synthetic:box:16 --size 16x16 --dof --aperture 1e30 -o $D/out.png", "--aperture 1e+30 blurs the volume into circles of confusion up to 1.9087e+29 px, more than a quarter of the image"},
      {"model rank sweep beyond int", "$SCRIM model --sweep-ranks 1:9223372036854775807", "--sweep-ranks '1:9223372036854775807': LAST must be at most 16777216 ranks"},
      {"transfer-function JSON with a syntax error", "$SCRIM render synthetic:box:16 --size 16x16 --tf $D/broken.json -o $D/out.png", "is not valid JSON: [json.exception.parse_error.101] parse error at line 2, column 11"},
      {"unknown command", "$SCRIM rendr synthetic:box:16", "unknown command 'rendr'; did you mean 'render'?", 1, 2},
      {"option without its value", "$SCRIM render $D/short.raw --dims --type uint8 -o $D/out.png", "--dims needs a value, but the next word is the option --type", 1, 2},
      {"output directory is a file", "$SCRIM render synthetic:box:16 --size 16x16 -o $D/file/out.png", "cannot write '$D/file/out.png': '$D/file' is a file, not a directory"},
      {"dims beyond int64", "$SCRIM render $D/short.raw --dims 99999999999999999999,1,1 --type uint8 -o $D/out.png", "--dims '99999999999999999999,1,1': 99999999999999999999 voxels is too large"},
      {"dims too many voxels", "$SCRIM render $D/short.raw --dims 9223372036854775807,1,1 --type uint8 -o $D/out.png", "size 9223372036854775807,1,1 has too many voxels to address with 64-bit offsets"},
      {"an output that is a FIFO", "mkfifo $D/fifo.png; $SCRIM render synthetic:box:16 --size 16x16 -o $D/fifo.png", "cannot write '$D/fifo.png': it exists and is not a regular file (a device, FIFO or socket), which scrim would replace"},
      {"non-finite azimuth", "$SCRIM render synthetic:box:16 --size 16x16 --azimuth inf -o $D/out.png", "--azimuth inf must be a finite angle in degrees"},
      {"elevation too close to 90", "$SCRIM render synthetic:box:16 --size 16x16 --elevation 89.99999999 -o $D/out.png", "--elevation 89.99999999 must lie strictly between -90 and 90 degrees"},
      {"orthographic zoom too large", "$SCRIM render synthetic:box:16 --size 16x16 --ortho --zoom 1e300 -o $D/out.png", "--zoom 1e+300 (a view 2.59808e-299 high) over 16 pixels makes pixels 1.6238e-300 world units apart"},
      {"eye beyond double range", "$SCRIM render synthetic:box:16 --size 16x16 --eye 1e308,0,0 -o $D/out.png", "camera eye (1e+308,0,0) or look-at point (7.5,7.5,7.5) lies beyond ±1e+150 world units"},
      {"infinite opacity unit", "$SCRIM render synthetic:box:16 --size 16x16 --opacity-unit inf -o $D/out.png", "--opacity-unit inf must be a positive, finite distance (world units)"},
      {"NaN as the NaN value", "$SCRIM render synthetic:box:16 --size 16x16 --nan-value nan -o $D/out.png", "--nan-value nan must be a finite value (what NaN and Inf voxels become)"},
      {"NaN value beyond float32", "$SCRIM render $D/nan.raw --dims 8,8,8 --type float32 --size 16x16 --nan-value 1e308 -o $D/out.png", "--nan-value 1e+308 does not fit the float32 voxels of '$D/nan.raw' (at most ±3.4e38)"},
      {"raw options for a file with a header", "$SCRIM render $DATA/neghip/neghip.nhdr --spacing 1,1,2 --size 16x16 -o $D/out.png", "--dims, --type, --endian, --spacing and --header-skip describe headerless raw files;"},
      {"a whole-number option beyond int", "$SCRIM render synthetic:box:16 --height 99999999999 -o $D/out.png", "--height '99999999999' is not a whole number from -2147483648 to 2147483647", 1, 2},
      {"ert threshold just above 1", "$SCRIM render synthetic:box:16 --size 16x16 --ert-threshold 1.0000001 -o $D/out.png", "--ert-threshold 1.0000001 must lie in (0, 1]"},
      {"exact and an ert threshold together", "$SCRIM render synthetic:box:16 --size 16x16 --exact --ert-threshold 0.5 -o $D/out.png", "give --exact (early ray termination at 0.999995) or --ert-threshold, not both"},
      {"infinite specular power", "$SCRIM render synthetic:box:16 --size 16x16 --shade --specular-power inf -o $D/out.png", "--specular-power inf must be a non-negative, finite exponent"},
      {"composite-bench background not premultiplied", "$SCRIM composite-bench --size 16x16 --frames 1 --background 2,0,0,1", "--background 2,0,0,1 must be premultiplied r,g,b,a in [0, 1] with r, g, b ≤ a"},
      {"render delay of 1e308 ms", "$SCRIM composite-bench --size 16x16 --frames 1 --render-delay uniform:1e308,1e308", "a delay of 1e+308 ms is more than 600000 ms (10 minutes) that a benchmark frame may sleep"},
      {"model with too many ranks", "$SCRIM model --ranks 2147483647 --algorithm radix-k", "--ranks 2147483647 must be at most 16777216 (2^24)"},
      {"sweep of too many frames", "$SCRIM sweep synthetic:box:8 --size 8x8 --frames 10001 -o $D/frames", "--frames 10001 must be between 2 (front and back) and 10000"},
      {"compositing option unknown to the scene", "$SCRIM render --scene $D/compositing.json --size 16x16 -o $D/out.png", "compositing option \"bogus\" is not an option of scrim render; the compositing options are"},
      {"ranks given other composite-bench frames", "if [ $OMPI_COMM_WORLD_RANK = 1 ]; then n=2; else n=1; fi; exec $SCRIM composite-bench --size 16x16 --compositors radix-k --frames $n", "rank 1: this rank was given other parameters than rank 0 (size, compositors, frames or outputs differ)", 2, 1},
      {"a rank listing presets alone", "if [ $OMPI_COMM_WORLD_RANK = 1 ]; then l=--list-presets; fi; exec $SCRIM render synthetic:box:16 --size 16x16 $l -o $D/out.png", "rank 1: this rank was given other parameters than rank 0 (--list-presets, --list-compositors)", 2, 1},
      {"a bad option on one rank", "if [ $OMPI_COMM_WORLD_RANK = 1 ]; then x=--fastest; fi; exec $SCRIM render synthetic:box:16 --size 16x16 $x -o $D/out.png", "rank 1: The following argument was not expected: --fastest", 2, 2},
      {"help on one rank", "if [ $OMPI_COMM_WORLD_RANK = 1 ]; then x=--help; fi; exec $SCRIM render synthetic:box:16 --size 16x16 $x -o $D/out.png", "rank 1: this rank was asked for --help or --version, the others were not", 2, 2},
      {"too many threads on one rank", "if [ $OMPI_COMM_WORLD_RANK = 1 ]; then t=65536; else t=1; fi; exec $SCRIM render synthetic:box:16 --size 16x16 --threads $t -o $D/out.png", "rank 1: --threads 65536 is more than the ", 2, 1},
      {"a missing params file on one rank", "if [ $OMPI_COMM_WORLD_RANK = 1 ]; then p=$D/nothere.json; else p=$D/params.json; fi; exec $SCRIM render synthetic:box:16 --size 16x16 --params $p -o $D/out.png", "rank 1: cannot open calibration file '$D/nothere.json': No such file or directory", 2, 1},
      {"an unwritable output directory on one rank", "if [ $OMPI_COMM_WORLD_RANK = 1 ]; then o=$D/missing/out.png; else o=$D/out.png; fi; exec $SCRIM render synthetic:box:16 --size 16x16 -o $o", "rank 1: cannot write '$D/missing/out.png': directory '$D/missing' does not exist", 2, 1},
      {"sweep timings equal to its volume", "$SCRIM sweep $D/short.raw --dims 10,10,10 --type uint8 --size 8x8 --frames 2 --timings $D/short.raw -o $D/frames", "--timings '$D/short.raw' is the input file '$D/short.raw'; scrim never overwrites its inputs"},
      {"an empty volume name", "$SCRIM render '' --size 16x16 -o $D/out.png", "the volume is given an empty name; give a file (or leave it out for the built-in scene)"},
      {"an empty timings name", "$SCRIM render synthetic:box:16 --size 16x16 --timings '' -o $D/out.png", "--timings is given an empty name; give a file"},
      {"an empty compositing value", "$SCRIM render synthetic:box:16 --size 16x16 --params '' -o $D/out.png", "--params is given an empty value; give one, or leave the option out"},
      {"composite-bench encodings with an unknown one", "$SCRIM composite-bench --size 16x16 --frames 1 --encodings dense,bogus", "--encoding 'bogus' must be one of dense, sparse, auto"},
      {"ranks given other sweep frames", "if [ $OMPI_COMM_WORLD_RANK = 1 ]; then n=3; else n=2; fi; exec $SCRIM sweep synthetic:sphere:8 --size 8x8 --frames $n -o $D/frames", "rank 1: this rank was given other parameters than rank 0 (--frames, --fps or --out differ)", 2, 1},
      {"ranks given other calibration repeats", "if [ $OMPI_COMM_WORLD_RANK = 1 ]; then r=5; else r=3; fi; exec $SCRIM calibrate --repeats $r -o $D/t.json", "rank 1: this rank was given other parameters than rank 0 (--repeats, --threads or -o differ)", 2, 1},
      {"info dims not whole numbers", "$SCRIM info $D/short.raw --dims 1e30,1,1 --type uint8", "--dims '1e30,1,1' must be three whole numbers X,Y,Z"},
      {"a volume one voxel wide", "$SCRIM render $D/slab.raw --dims 1,1,64 --type uint8 --size 16x16 -o $D/out.png", "volume '$D/slab.raw' is 1×1×64 voxels: the ray caster needs at least 2 along every axis"},
      {"a VTI one voxel thick", "$SCRIM render $D/slab.vti --size 16x16 -o $D/out.png", "volume '$D/slab.vti' is 8×8×1 voxels: the ray caster needs at least 2 along every axis"},
      {"NRRD magic without a version", "$SCRIM render $D/bare.nrrd --size 16x16 -o $D/out.png", "the magic 'NRRD' is not a NRRD version scrim reads; it must be one of NRRD0001..NRRD0005"},
      {"a step longer than the volume", "$SCRIM render synthetic:box:16 --size 16x16 --step 100 -o $D/out.png", "--step 100 is longer than the volume's diagonal (25.9808 of its smallest spacing): rays would take one sample at most, most of them none, and the image would be blank; use --step 25.9808 or less"},
      {"a required option left out", "$SCRIM sweep synthetic:sphere:8 --size 8x8 --frames 2", "give -o,--out: A new or empty directory for PNG frames, or FILE.mp4", 1, 2},
  };
  return r;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  return s;
}

// The inputs every row may use, in a fresh directory.
void make_inputs(const fs::path& d, bool hdf5) {
  const std::string neghip = testing::read_file(testing::data_path("neghip/neghip.raw"));
  testing::write_file(d / "short.raw", neghip.substr(0, 1000));
  testing::write_file(d / "big.raw", neghip + neghip);
  testing::write_file(d / "vol.npy", neghip);
  testing::write_file(d / "locked.raw", neghip);
  testing::write_file(d / "short.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 66 66 66\nencoding: raw\n\n" +
                                            neghip.substr(0, 5000));
  testing::write_file(d / "short.vti", "<VTKFile type=\"ImageData\"><ImageData WholeExtent=\"0 3 0 3 0 3\"");
  testing::write_file(d / "empty.json", R"([{"Name": "empty", "RGBPoints": []}])");
  std::string nan(8 * 8 * 8 * 4, '\0');
  const float values[2] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()};
  std::memcpy(nan.data() + 4 * 10, &values[0], 4);
  std::memcpy(nan.data() + 4 * 100, &values[1], 4);
  testing::write_file(d / "nan.raw", nan);
  testing::write_file(d / "params.json", R"({"alpha_s": 1e-6, "beta_s_per_pixel": 1e-9, "gamma_s_per_pixel": 1e-10})");
  testing::write_file(d / "scene.json", R"({"volume": "synthetic:box:16"})");
  testing::write_file(d / "threads.json", R"({"volume": "synthetic:box:16", "render": {"threads": -3}})");
  testing::write_file(d / "compositing.json",
                      R"({"volume": "synthetic:box:16", "compositing": {"compositor": "radix-k", "options": {"bogus": "1"}}})");
  testing::write_file(d / "single.json", R"({"Name": "Only", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]})");
  testing::write_file(d / "bright.json", R"({"Name": "bright", "RGBPoints": [0, -5, 0, 0, 1, 7, 1, 1]})");
  testing::write_file(d / "broken.json", "{\"Name\": \"broken\", \"RGBPoints\": [0, 0, 0, 0,\n 1, 1, 1, ]}\n");
  testing::write_file(d / "slab.raw", std::string(64, '\0'));
  testing::write_file(d / "file", "a file, not a directory\n");
  auto nrrd = [&](const char* name, const std::string& magic, const std::string& fields, const std::string& data) {
    testing::write_file(d / name, magic + "\ntype: uint8\ndimension: 3\n" + fields + "\n" + data);
  };
  nrrd("version.nrrd", "NRRD0009", "sizes: 4 4 4\nencoding: raw\n", std::string(64, '\0'));
  nrrd("vectors.nrrd", "NRRD0004", "sizes: 3 8 8\nkinds: 3-vector space space\nencoding: raw\n", std::string(192, '\0'));
  nrrd("kinds.nrrd", "NRRD0004", "sizes: 4 4 4\nkinds: space space\nencoding: raw\n", std::string(64, '\0'));
  nrrd("skip.nrrd", "NRRD0004", "sizes: 2 2 2\nencoding: raw\nbyte skip: 100\n", "12345678");
  nrrd("lines.nrrd", "NRRD0004", "sizes: 2 2 2\nencoding: raw\nline skip: 5\n", "12345678\n");
  nrrd("bare.nrrd", "NRRD", "sizes: 2 2 2\nencoding: raw\n", "12345678");
  std::string slab_values;
  for (int i = 0; i < 64; ++i) slab_values += std::to_string(i) + " ";
  testing::write_file(d / "slab.vti",
                      "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
                      "<ImageData WholeExtent=\"0 7 0 7 0 0\" Origin=\"0 0 0\" Spacing=\"1 1 1\"><Piece Extent=\"0 7 0 7 0 0\">"
                      "<PointData Scalars=\"a\"><DataArray type=\"UInt8\" Name=\"a\" format=\"ascii\">" +
                          slab_values + "</DataArray></PointData></Piece></ImageData></VTKFile>\n");
  testing::write_file(d / "word.nrrd", "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nencoding: ascii\n\n1 2\nfour 4 5 6 7 8\n");
  testing::write_file(d / "huge.nrrd", "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nencoding: ascii\n\n1 2 1e999 4 5 6 7 8\n");
  testing::write_file(d / "nul.nrrd", std::string("NRRD0004\ntype: uint8\0\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n12345678", 71));
  if (!hdf5) return;
  const std::string py = "import h5py, numpy; h5py.File('" + (d / "f.h5").string() +
                         "', 'w').create_dataset('/density', data=numpy.zeros((4, 4, 4), 'f4')); h5py.File('" +
                         (d / "full.h5").string() + "', 'w').create_dataset('/d', data=numpy.zeros((16, 16, 16), 'f4'))";
  ASSERT_EQ(std::system(("/usr/bin/python3 -c \"" + py + "\"").c_str()), 0) << "h5py could not write the test file";
  // A copy cut short, as an interrupted download leaves it.
  testing::write_file(d / "t.h5", testing::read_file(d / "full.h5").substr(0, 2000));
  std::filesystem::remove(d / "full.h5");
}

// Every regular file of the directory and its bytes (root reads mode-000 files too).
std::map<fs::path, std::string> snapshot(const fs::path& d) {
  std::map<fs::path, std::string> files;
  for (const auto& e : fs::directory_iterator(d))
    if (e.is_regular_file()) files[e.path()] = testing::read_file(e.path());
  return files;
}

// The files added, removed or changed between two snapshots (empty when none).
std::string differences(const std::map<fs::path, std::string>& before, const std::map<fs::path, std::string>& after) {
  std::string out;
  for (const auto& [path, bytes] : before) {
    auto it = after.find(path);
    if (it == after.end()) out += " removed " + path.filename().string();
    else if (it->second != bytes) out += " changed " + path.filename().string();
  }
  for (const auto& [path, bytes] : after)
    if (!before.count(path)) out += " added " + path.filename().string();
  return out;
}

class BadInput : public ::testing::TestWithParam<int> {};

TEST_P(BadInput, GivesItsMessageAndKeepsItsGuarantees) {
  const Row& row = rows()[static_cast<std::size_t>(GetParam())];
  testing::TempDir dir;
  const fs::path d = dir.path();
  make_inputs(d, row.script.find(".h5") != std::string::npos);
  const auto before = snapshot(d);
  const std::string data = testing::data_path("").string();
  const std::string script = replace_all(replace_all(row.script, "$DATA", data), "$D", d.string());
  const std::string message = replace_all(row.message, "$D", d.string());
  // One process runs without a launcher, as `scrim render` does by default.
  testing::CommandResult r = row.ranks > 1 ? testing::run_mpi_script(row.ranks, script, 60) : testing::run_script(script, 60);
  EXPECT_NE(r.exit_code, 124) << row.name << ": timed out (a hang)";
  if (row.ranks == 1 || row.exit_code == 0)
    EXPECT_EQ(r.exit_code, row.exit_code) << row.name << "\n" << r.output;
  else
    EXPECT_NE(r.exit_code, 0) << row.name << "\n" << r.output;
  EXPECT_THAT(r.output, HasSubstr(message)) << row.name;
  // Nothing written but the image of a row that renders, nothing the user gave changed.
  auto after = snapshot(d);
  if (row.exit_code == 0) after.erase(d / "out.png");
  for (const char* out : {"out.png", "out.npy", "out.tiff", "missing", "t.json", "frames"})
    if (row.exit_code != 0) {
      EXPECT_FALSE(fs::exists(d / out)) << row.name << ": wrote " << out;
    }
  EXPECT_EQ(differences(before, after), "") << row.name;
}

INSTANTIATE_TEST_SUITE_P(Matrix, BadInput, ::testing::Range(0, static_cast<int>(rows().size())), [](const auto& param_info) {
  std::string name = rows()[static_cast<std::size_t>(param_info.param)].name;
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return name;
});

// Every row, with its message, is in the documented table.
TEST(BadInputMatrix, EveryRowIsDocumented) {
  const std::string doc = testing::read_file(fs::path(SCRIM_DATA_DIR).parent_path() / "docs" / "bad_input.md");
  for (const Row& row : rows()) {
    EXPECT_THAT(doc, HasSubstr("| " + row.name + " |")) << "docs/bad_input.md lacks the row '" << row.name << "'";
    // The message as the table shows it: scratch paths as DIR.
    EXPECT_THAT(doc, HasSubstr(replace_all(row.message, "$D", "DIR"))) << "docs/bad_input.md: the message of '" << row.name
                                                                        << "'";
  }
}

}  // namespace
}  // namespace scrim
