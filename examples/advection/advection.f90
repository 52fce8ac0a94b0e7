! Linear advection of a blob, u_t + c . grad u = 0, on a periodic N^3 grid, decomposed in z slabs
! (each rank nz/P planes, with one ghost plane below), first-order upwind, rendered in situ with
! scrim's Fortran module every few steps into a movie: an MP4, or a folder of PNG frames. Given a
! dump directory, it also writes the field there (float64 raw, x fastest) at each frame, so that
! `scrim render` can render it from disk.
!
!   mpirun -np 3 advection [n steps every movie(FILE.mp4|DIR) dumpdir(DIR|-)]
program advection
  use mpi
  use scrim
  implicit none
  integer :: n = 40, steps = 40, every = 20
  character(len=256) :: movie = 'advection.mp4', dumpdir = '-', arg
  integer :: ierr, rank, nranks, z0, z1, nzl, s, x, y, z, provided, below, above, fh
  real(c_double), allocatable, target :: u(:, :, :), un(:, :, :)
  real(c_double), parameter :: cx = 0.4d0, cy = 0.2d0, cz = 0.3d0   ! Courant numbers (upwind: >= 0, sum <= 1)
  real(c_double) :: r2
  type(c_ptr) :: renderer
  character(len=512) :: frame
  integer(kind=MPI_OFFSET_KIND) :: offset

  call MPI_Init_thread(MPI_THREAD_FUNNELED, provided, ierr)
  call MPI_Comm_rank(MPI_COMM_WORLD, rank, ierr)
  call MPI_Comm_size(MPI_COMM_WORLD, nranks, ierr)
  if (command_argument_count() >= 5) then
    call get_command_argument(1, arg); read(arg, *) n
    call get_command_argument(2, arg); read(arg, *) steps
    call get_command_argument(3, arg); read(arg, *) every
    call get_command_argument(4, movie)
    call get_command_argument(5, dumpdir)
  end if
  z0 = n * rank / nranks          ! this rank's planes z0 .. z1-1 (0-based, as scrim counts)
  z1 = n * (rank + 1) / nranks
  nzl = z1 - z0
  below = modulo(rank - 1, nranks)
  above = modulo(rank + 1, nranks)
  allocate(u(n, n, 0:nzl), un(n, n, 0:nzl))   ! plane 0: the ghost from the rank below
  do z = 1, nzl
    do y = 1, n
      do x = 1, n
        r2 = ((x - 1) - 0.3d0 * n)**2 + ((y - 1) - 0.5d0 * n)**2 + ((z0 + z - 1) - 0.35d0 * n)**2
        u(x, y, z) = exp(-r2 / (0.01d0 * n * n))
      end do
    end do
  end do

  call scrim_create(MPI_COMM_WORLD, renderer, ierr); call check('scrim_create')
  call scrim_set_grid(renderer, [n, n, n], ierr); call check('scrim_set_grid')
  call scrim_set_image_size(renderer, 200, 160, ierr); call check('scrim_set_image_size')
  call scrim_set_orbit_camera(renderer, 30d0, 20d0, 1.0d0, ierr); call check('scrim_set_orbit_camera')
  call scrim_set_transfer_function(renderer, 'Cool to Warm', 0d0, 1d0, ierr); call check('scrim_set_transfer_function')
  call scrim_set_option(renderer, 'exact', '', ierr); call check('scrim_set_option')
  call scrim_movie_open(renderer, trim(movie), 5d0, ierr); call check('scrim_movie_open')

  do s = 0, steps
    if (mod(s, every) == 0) then
      ! The interior planes, in place (u and un swap below: hand over the current one).
      call scrim_clear_blocks(renderer, ierr)
      call scrim_add_block(renderer, u(:, :, 1:nzl), [0, 0, z0], ierr); call check('scrim_add_block')
      call scrim_set_time_step(renderer, s, s * 1d0, ierr)
      call scrim_movie_add_frame(renderer, ierr); call check('scrim_movie_add_frame')
      if (trim(dumpdir) /= '-') then
        write(frame, '(a, a, i6.6, a)') trim(dumpdir), '/advection_', s, '.raw'
        call MPI_File_open(MPI_COMM_WORLD, trim(frame), MPI_MODE_CREATE + MPI_MODE_WRONLY, MPI_INFO_NULL, fh, ierr)
        offset = int(z0, MPI_OFFSET_KIND) * n * n * 8
        call MPI_File_write_at_all(fh, offset, u(:, :, 1:nzl), n * n * nzl, MPI_DOUBLE_PRECISION, &
                                   MPI_STATUS_IGNORE, ierr)
        call MPI_File_close(fh, ierr)
      end if
      if (rank == 0) print '(a, i0)', 'advection: frame at step ', s
    end if
    if (s == steps) exit
    ! The ghost plane: the top plane of the rank below (periodic).
    call MPI_Sendrecv(u(:, :, nzl), n * n, MPI_DOUBLE_PRECISION, above, 0, u(:, :, 0), n * n, &
                      MPI_DOUBLE_PRECISION, below, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE, ierr)
    do z = 1, nzl
      do y = 1, n
        do x = 1, n
          un(x, y, z) = u(x, y, z) - cx * (u(x, y, z) - u(modulo(x - 2, n) + 1, y, z)) &
                                   - cy * (u(x, y, z) - u(x, modulo(y - 2, n) + 1, z)) &
                                   - cz * (u(x, y, z) - u(x, y, z - 1))
        end do
      end do
    end do
    u(:, :, 1:nzl) = un(:, :, 1:nzl)
  end do

  call scrim_movie_close(renderer, ierr); call check('scrim_movie_close')
  if (rank == 0) print '(a, a)', 'advection: wrote ', trim(movie)
  call scrim_destroy(renderer, ierr)
  call MPI_Finalize(ierr)

contains

  subroutine check(what)
    character(len=*), intent(in) :: what
    if (ierr /= SCRIM_OK) then
      if (rank == 0) print '(a, a, a, a)', 'advection: ', what, ': ', scrim_last_error()
      call scrim_destroy(renderer, ierr)   ! an open movie goes with it: nothing half-written stays
      call MPI_Finalize(ierr)
      stop 1
    end if
  end subroutine

end program advection
