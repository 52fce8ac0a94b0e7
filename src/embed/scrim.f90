! The Fortran module of scrim (use scrim): the C API of scrim.h through iso_c_binding, as
! subroutines that end in an error code (ierr), as MPI's do. docs/embedding.md describes it.
!
!   use scrim
!   type(c_ptr) :: r
!   call scrim_create(MPI_COMM_WORLD, r, ierr)
!   call scrim_set_grid(r, [nx, ny, nz], ierr)
!   call scrim_add_block(r, u(1:mx, 1:my, 1:mz), [x0, y0, z0], ierr)   ! in place, ghost cells allowed
!   call scrim_render_to_file(r, 'frame_{step}.png', ierr)
!   call scrim_destroy(r, ierr)
!
! or a movie: scrim_movie_open(r, 'u.mp4', 10d0, ierr), every N steps scrim_movie_add_frame(r, ierr),
! at the end scrim_movie_close(r, ierr).
!
! Offsets are 0-based voxel indices into the whole grid (x, y, z), as in the C API.
module scrim
  use, intrinsic :: iso_c_binding
  implicit none
  private

  integer, parameter, public :: SCRIM_OK = 0, SCRIM_ERROR_ARGUMENT = 1, SCRIM_ERROR_INPUT = 2, &
                                SCRIM_ERROR_UNSUPPORTED = 3, SCRIM_ERROR_MPI = 4, SCRIM_ERROR_MEMORY = 5, &
                                SCRIM_ERROR_INTERNAL = 6
  integer, parameter, public :: SCRIM_UINT8 = 0, SCRIM_INT8 = 1, SCRIM_UINT16 = 2, SCRIM_INT16 = 3, &
                                SCRIM_UINT32 = 4, SCRIM_INT32 = 5, SCRIM_FLOAT32 = 6, SCRIM_FLOAT64 = 7

  public :: c_ptr, c_null_ptr, c_float, c_double
  public :: scrim_create, scrim_destroy, scrim_set_grid, scrim_add_block, scrim_clear_blocks, scrim_set_option, &
            scrim_set_image_size, scrim_set_orbit_camera, scrim_set_transfer_function, scrim_set_time_step, &
            scrim_render, scrim_render_to_file, scrim_last_error, scrim_version, &
            scrim_movie_open, scrim_movie_add_frame, scrim_movie_close

  ! A block: a 3-D array of real(c_float) or real(c_double), (x, y, z), read in place.
  interface scrim_add_block
    module procedure add_block_float64, add_block_float32
  end interface

  interface
    integer(c_int) function c_create_f(comm, out) bind(C, name='scrim_create_f')
      import :: c_int, c_ptr
      integer(c_int), value :: comm
      type(c_ptr) :: out
    end function
    integer(c_int) function c_destroy(r) bind(C, name='scrim_destroy')
      import :: c_int, c_ptr
      type(c_ptr), value :: r
    end function
    integer(c_int) function c_set_grid(r, dims, spacing, origin) bind(C, name='scrim_set_grid')
      import :: c_int, c_ptr, c_int64_t, c_double
      type(c_ptr), value :: r
      integer(c_int64_t), intent(in) :: dims(3)
      real(c_double), intent(in) :: spacing(3), origin(3)
    end function
    integer(c_int) function c_add_block_strided(r, data, type, offset, shape, row, slice) &
        bind(C, name='scrim_add_block_strided')
      import :: c_int, c_ptr, c_int64_t
      type(c_ptr), value :: r, data
      integer(c_int), value :: type
      integer(c_int64_t), intent(in) :: offset(3), shape(3)
      integer(c_int64_t), value :: row, slice
    end function
    integer(c_int) function c_clear_blocks(r) bind(C, name='scrim_clear_blocks')
      import :: c_int, c_ptr
      type(c_ptr), value :: r
    end function
    integer(c_int) function c_set_option(r, name, value) bind(C, name='scrim_set_option')
      import :: c_int, c_ptr, c_char
      type(c_ptr), value :: r
      character(kind=c_char), intent(in) :: name(*), value(*)
    end function
    integer(c_int) function c_set_image_size(r, w, h) bind(C, name='scrim_set_image_size')
      import :: c_int, c_ptr
      type(c_ptr), value :: r
      integer(c_int), value :: w, h
    end function
    integer(c_int) function c_set_orbit_camera(r, az, el, zoom) bind(C, name='scrim_set_orbit_camera')
      import :: c_int, c_ptr, c_double
      type(c_ptr), value :: r
      real(c_double), value :: az, el, zoom
    end function
    integer(c_int) function c_set_transfer_function(r, preset, lo, hi) bind(C, name='scrim_set_transfer_function')
      import :: c_int, c_ptr, c_char, c_double
      type(c_ptr), value :: r
      character(kind=c_char), intent(in) :: preset(*)
      real(c_double), value :: lo, hi
    end function
    integer(c_int) function c_set_time_step(r, step, time) bind(C, name='scrim_set_time_step')
      import :: c_int, c_ptr, c_int64_t, c_double
      type(c_ptr), value :: r
      integer(c_int64_t), value :: step
      real(c_double), value :: time
    end function
    integer(c_int) function c_render(r, rgba, capacity) bind(C, name='scrim_render')
      import :: c_int, c_ptr, c_size_t
      type(c_ptr), value :: r, rgba
      integer(c_size_t), value :: capacity
    end function
    integer(c_int) function c_render_to_file(r, path) bind(C, name='scrim_render_to_file')
      import :: c_int, c_ptr, c_char
      type(c_ptr), value :: r
      character(kind=c_char), intent(in) :: path(*)
    end function
    integer(c_int) function c_movie_open(r, path, fps) bind(C, name='scrim_movie_open')
      import :: c_int, c_ptr, c_char, c_double
      type(c_ptr), value :: r
      character(kind=c_char), intent(in) :: path(*)
      real(c_double), value :: fps
    end function
    integer(c_int) function c_movie_add_frame(r) bind(C, name='scrim_movie_add_frame')
      import :: c_int, c_ptr
      type(c_ptr), value :: r
    end function
    integer(c_int) function c_movie_close(r) bind(C, name='scrim_movie_close')
      import :: c_int, c_ptr
      type(c_ptr), value :: r
    end function
    type(c_ptr) function c_last_error() bind(C, name='scrim_last_error')
      import :: c_ptr
    end function
    type(c_ptr) function c_version() bind(C, name='scrim_version')
      import :: c_ptr
    end function
    integer(c_size_t) function c_strlen(s) bind(C, name='strlen')
      import :: c_size_t, c_ptr
      type(c_ptr), value :: s
    end function
  end interface

contains

  function c_string(text) result(s)
    character(len=*), intent(in) :: text
    character(kind=c_char, len=:), allocatable :: s
    s = trim(text) // c_null_char
  end function

  function fortran_string(p) result(s)
    type(c_ptr), intent(in) :: p
    character(len=:), allocatable :: s
    character(kind=c_char), pointer :: chars(:)
    integer :: i, n
    n = int(c_strlen(p))
    call c_f_pointer(p, chars, [n])
    allocate(character(len=n) :: s)
    do i = 1, n
      s(i:i) = chars(i)
    end do
  end function

  ! Collective. `comm`: a Fortran MPI communicator handle (use mpi; with use mpi_f08, comm%MPI_VAL).
  subroutine scrim_create(comm, r, ierr)
    integer, intent(in) :: comm
    type(c_ptr), intent(out) :: r
    integer, intent(out) :: ierr
    r = c_null_ptr
    ierr = c_create_f(int(comm, c_int), r)
  end subroutine

  subroutine scrim_destroy(r, ierr)
    type(c_ptr), intent(inout) :: r
    integer, intent(out) :: ierr
    ierr = c_destroy(r)
    r = c_null_ptr
  end subroutine

  ! The whole grid: dims (x, y, z) voxels; spacing and origin optional (1,1,1 and 0,0,0).
  subroutine scrim_set_grid(r, dims, ierr, spacing, origin)
    type(c_ptr), intent(in) :: r
    integer, intent(in) :: dims(3)
    integer, intent(out) :: ierr
    real(c_double), intent(in), optional :: spacing(3), origin(3)
    real(c_double) :: s(3), o(3)
    s = 1
    o = 0
    if (present(spacing)) s = spacing
    if (present(origin)) o = origin
    ierr = c_set_grid(r, int(dims, c_int64_t), s, o)
  end subroutine

  ! The array (or a section of one, e.g. the interior u(1:nx,1:ny,1:nz) of an array with ghost
  ! cells) must have the TARGET attribute (or be a pointer) and stay allocated: scrim reads it in
  ! place at every render, with its strides. Its first dimension must be contiguous.
  subroutine add_block_float64(r, a, offset, ierr)
    type(c_ptr), intent(in) :: r
    real(c_double), intent(in), target :: a(:, :, :)
    integer, intent(in) :: offset(3)
    integer, intent(out) :: ierr
    call add_block_any(r, c_loc(a(1, 1, 1)), SCRIM_FLOAT64, shape(a), element_strides(a), offset, ierr)
  contains
    function element_strides(x) result(s)
      real(c_double), intent(in), target :: x(:, :, :)
      integer(c_int64_t) :: s(3)
      s = strides_of(c_loc(x(1, 1, 1)), c_loc(x(min(2, size(x, 1)), 1, 1)), c_loc(x(1, min(2, size(x, 2)), 1)), &
                     c_loc(x(1, 1, min(2, size(x, 3)))), 8, shape(x))
    end function
  end subroutine

  subroutine add_block_float32(r, a, offset, ierr)
    type(c_ptr), intent(in) :: r
    real(c_float), intent(in), target :: a(:, :, :)
    integer, intent(in) :: offset(3)
    integer, intent(out) :: ierr
    call add_block_any(r, c_loc(a(1, 1, 1)), SCRIM_FLOAT32, shape(a), element_strides(a), offset, ierr)
  contains
    function element_strides(x) result(s)
      real(c_float), intent(in), target :: x(:, :, :)
      integer(c_int64_t) :: s(3)
      s = strides_of(c_loc(x(1, 1, 1)), c_loc(x(min(2, size(x, 1)), 1, 1)), c_loc(x(1, min(2, size(x, 2)), 1)), &
                     c_loc(x(1, 1, min(2, size(x, 3)))), 4, shape(x))
    end function
  end subroutine

  ! Element strides (x, y, z) from the addresses of neighbouring elements (an axis of length 1
  ! gets its contiguous stride).
  function strides_of(p0, px, py, pz, bytes, n) result(s)
    type(c_ptr), intent(in) :: p0, px, py, pz
    integer, intent(in) :: bytes, n(3)
    integer(c_int64_t) :: s(3)
    integer(c_intptr_t) :: a0
    a0 = transfer(p0, a0)
    s(1) = (transfer(px, a0) - a0) / bytes
    s(2) = (transfer(py, a0) - a0) / bytes
    s(3) = (transfer(pz, a0) - a0) / bytes
    if (n(1) == 1) s(1) = 1
    if (n(2) == 1) s(2) = n(1) * s(1)
    if (n(3) == 1) s(3) = n(2) * s(2)
  end function

  subroutine add_block_any(r, data, type, n, strides, offset, ierr)
    type(c_ptr), intent(in) :: r, data
    integer, intent(in) :: type, n(3), offset(3)
    integer(c_int64_t), intent(in) :: strides(3)
    integer, intent(out) :: ierr
    if (strides(1) /= 1 .and. n(1) > 1) then
      ierr = SCRIM_ERROR_UNSUPPORTED  ! rows are read in place: x must be contiguous (not a(1:n:2, ...))
      return
    end if
    ierr = c_add_block_strided(r, data, int(type, c_int), int(offset, c_int64_t), int(n, c_int64_t), &
                               strides(2), strides(3))
  end subroutine

  subroutine scrim_clear_blocks(r, ierr)
    type(c_ptr), intent(in) :: r
    integer, intent(out) :: ierr
    ierr = c_clear_blocks(r)
  end subroutine

  ! A `scrim render` option by its long name; value '' for a flag.
  subroutine scrim_set_option(r, name, value, ierr)
    type(c_ptr), intent(in) :: r
    character(len=*), intent(in) :: name, value
    integer, intent(out) :: ierr
    ierr = c_set_option(r, c_string(name), c_string(value))
  end subroutine

  subroutine scrim_set_image_size(r, width, height, ierr)
    type(c_ptr), intent(in) :: r
    integer, intent(in) :: width, height
    integer, intent(out) :: ierr
    ierr = c_set_image_size(r, int(width, c_int), int(height, c_int))
  end subroutine

  subroutine scrim_set_orbit_camera(r, azimuth, elevation, zoom, ierr)
    type(c_ptr), intent(in) :: r
    real(c_double), intent(in) :: azimuth, elevation, zoom
    integer, intent(out) :: ierr
    ierr = c_set_orbit_camera(r, azimuth, elevation, zoom)
  end subroutine

  ! A preset over lo..hi (lo == hi: each frame's data range).
  subroutine scrim_set_transfer_function(r, preset, lo, hi, ierr)
    type(c_ptr), intent(in) :: r
    character(len=*), intent(in) :: preset
    real(c_double), intent(in) :: lo, hi
    integer, intent(out) :: ierr
    ierr = c_set_transfer_function(r, c_string(preset), lo, hi)
  end subroutine

  subroutine scrim_set_time_step(r, step, time, ierr)
    type(c_ptr), intent(in) :: r
    integer, intent(in) :: step
    real(c_double), intent(in) :: time
    integer, intent(out) :: ierr
    ierr = c_set_time_step(r, int(step, c_int64_t), time)
  end subroutine

  ! Collective. On rank 0, rgba (premultiplied RGBA, rows top to bottom: 4*width*height) holds
  ! the image; other ranks may pass an array of any size.
  subroutine scrim_render(r, rgba, ierr)
    type(c_ptr), intent(in) :: r
    real(c_float), intent(inout), target, contiguous :: rgba(:)
    integer, intent(out) :: ierr
    if (size(rgba) > 0) then
      ierr = c_render(r, c_loc(rgba), int(size(rgba), c_size_t))
    else
      ierr = c_render(r, c_null_ptr, 0_c_size_t)
    end if
  end subroutine

  ! Collective. Writes a .png or .npy on rank 0; '{step}' in the path becomes the time step.
  subroutine scrim_render_to_file(r, path, ierr)
    type(c_ptr), intent(in) :: r
    character(len=*), intent(in) :: path
    integer, intent(out) :: ierr
    ierr = c_render_to_file(r, c_string(path))
  end subroutine

  ! Collective. A movie of the renderer's frames: 'FILE.mp4' (ffmpeg) or a new or empty directory of
  ! PNG frames; fps: the MP4's frame rate. It appears at scrim_movie_close, whole or not at all.
  subroutine scrim_movie_open(r, path, fps, ierr)
    type(c_ptr), intent(in) :: r
    character(len=*), intent(in) :: path
    real(c_double), intent(in) :: fps
    integer, intent(out) :: ierr
    ierr = c_movie_open(r, c_string(path), fps)
  end subroutine

  ! Collective. The blocks' current values as the movie's next frame.
  subroutine scrim_movie_add_frame(r, ierr)
    type(c_ptr), intent(in) :: r
    integer, intent(out) :: ierr
    ierr = c_movie_add_frame(r)
  end subroutine

  ! Collective. Writes the movie and closes it.
  subroutine scrim_movie_close(r, ierr)
    type(c_ptr), intent(in) :: r
    integer, intent(out) :: ierr
    ierr = c_movie_close(r)
  end subroutine

  ! The message of this thread's last failed call.
  function scrim_last_error() result(message)
    character(len=:), allocatable :: message
    message = fortran_string(c_last_error())
  end function

  function scrim_version() result(version)
    character(len=:), allocatable :: version
    version = fortran_string(c_version())
  end function

end module scrim
