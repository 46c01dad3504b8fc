! Embed isph in a Fortran 2008 program through iso_c_binding: run the 2D dam break for
! t_end seconds of coupling steps of h seconds and print the corner pressure and the
! right-wall force after each step (the loop of examples/c_embed/main.c).
!
!   cargo build --release -p isph-capi
!   gfortran -std=f2008 -Wall -Wextra -Werror examples/fortran_embed/dam_break.f90 \
!       -L target/release -lisph -Wl,-rpath,$PWD/target/release -o dam_break_f
!   ./dam_break_f cases/dam_break_2d.toml 0.5 0.01
!
! Arguments (all optional): case path, t_end (s), h (s); defaults
! cases/dam_break_2d.toml, 0.5, 0.01.
!
! Output, one line per coupling step:
!   t=<real> p_corner=<real> fx_right=<real> substeps=<int>
! Reals are written with 18 significant digits, enough to round-trip every double.
program dam_break
  use, intrinsic :: iso_c_binding, only: c_int, c_int32_t, c_int64_t, c_double, &
                                         c_size_t, c_char, c_ptr, c_null_ptr, &
                                         c_null_char, c_associated
  use, intrinsic :: iso_fortran_env, only: output_unit, error_unit
  implicit none

  ! ISPH_ABI_VERSION and the status values of include/isph.h (enum IsphStatus is a C
  ! int). Fortran names are case-insensitive, so the macro is renamed here: it would
  ! clash with the function isph_abi_version.
  integer(c_int32_t), parameter :: HEADER_ABI_VERSION = 1
  integer(c_int), parameter :: ISPH_STATUS_OK = 0

  ! struct IsphStepReport: same members in the same order. bind(C) gives it the C
  ! layout, including the 4 padding bytes after n_free_surface (offsets 0, 4, 8, 16,
  ! 24, 32; size 40). Fortran has no unsigned integers: uint32_t/uint64_t are read as
  ! the signed kinds of the same size.
  type, bind(C) :: IsphStepReport
    integer(c_int32_t) :: substeps           ! uint32_t
    integer(c_int32_t) :: cg_iterations_max  ! uint32_t
    integer(c_int64_t) :: cg_iterations      ! uint64_t
    real(c_double)     :: cg_residual
    integer(c_int32_t) :: n_free_surface     ! uint32_t
    real(c_double)     :: max_speed
  end type IsphStepReport

  ! struct IsphBodyLoad: force (N/m in 2D) and moment about the reference point.
  type, bind(C) :: IsphBodyLoad
    real(c_double) :: force(3)
    real(c_double) :: moment(3)
  end type IsphBodyLoad

  interface
    function isph_abi_version() bind(C, name="isph_abi_version") result(v)
      import :: c_int32_t
      integer(c_int32_t) :: v
    end function isph_abi_version

    function isph_component_new_from_file(path, out) &
        bind(C, name="isph_component_new_from_file") result(s)
      import :: c_int, c_char, c_ptr
      character(kind=c_char), dimension(*), intent(in) :: path
      type(c_ptr), intent(out) :: out
      integer(c_int) :: s
    end function isph_component_new_from_file

    subroutine isph_component_free(h) bind(C, name="isph_component_free")
      import :: c_ptr
      type(c_ptr), value :: h
    end subroutine isph_component_free

    function isph_last_error(h, buf, len, needed) bind(C, name="isph_last_error") result(s)
      import :: c_int, c_ptr, c_char, c_size_t
      type(c_ptr), value :: h
      character(kind=c_char), dimension(*), intent(out) :: buf
      integer(c_size_t), value :: len
      integer(c_size_t), intent(out) :: needed
      integer(c_int) :: s
    end function isph_last_error

    function isph_initialize(h) bind(C, name="isph_initialize") result(s)
      import :: c_int, c_ptr
      type(c_ptr), value :: h
      integer(c_int) :: s
    end function isph_initialize

    function isph_probe_index(h, name, out) bind(C, name="isph_probe_index") result(s)
      import :: c_int, c_ptr, c_char, c_size_t
      type(c_ptr), value :: h
      character(kind=c_char), dimension(*), intent(in) :: name
      integer(c_size_t), intent(out) :: out
      integer(c_int) :: s
    end function isph_probe_index

    function isph_body_index(h, name, out) bind(C, name="isph_body_index") result(s)
      import :: c_int, c_ptr, c_char, c_size_t
      type(c_ptr), value :: h
      character(kind=c_char), dimension(*), intent(in) :: name
      integer(c_size_t), intent(out) :: out
      integer(c_int) :: s
    end function isph_body_index

    function isph_do_step(h, t, step, report) bind(C, name="isph_do_step") result(s)
      import :: c_int, c_ptr, c_double, IsphStepReport
      type(c_ptr), value :: h
      real(c_double), value :: t
      real(c_double), value :: step
      type(IsphStepReport), intent(out) :: report
      integer(c_int) :: s
    end function isph_do_step

    function isph_terminate(h) bind(C, name="isph_terminate") result(s)
      import :: c_int, c_ptr
      type(c_ptr), value :: h
      integer(c_int) :: s
    end function isph_terminate

    function isph_time(h, out) bind(C, name="isph_time") result(s)
      import :: c_int, c_ptr, c_double
      type(c_ptr), value :: h
      real(c_double), intent(out) :: out
      integer(c_int) :: s
    end function isph_time

    function isph_probe_value(h, index, out) bind(C, name="isph_probe_value") result(s)
      import :: c_int, c_ptr, c_size_t, c_double
      type(c_ptr), value :: h
      integer(c_size_t), value :: index
      real(c_double), intent(out) :: out
      integer(c_int) :: s
    end function isph_probe_value

    function isph_body_load(h, index, out) bind(C, name="isph_body_load") result(s)
      import :: c_int, c_ptr, c_size_t, IsphBodyLoad
      type(c_ptr), value :: h
      integer(c_size_t), value :: index
      type(IsphBodyLoad), intent(out) :: out
      integer(c_int) :: s
    end function isph_body_load

    ! The C library's exit(): ends the program with a status, without the "STOP"
    ! message a Fortran STOP with a code prints.
    subroutine c_exit(status) bind(C, name="exit")
      import :: c_int
      integer(c_int), value :: status
    end subroutine c_exit
  end interface

  character(len=:), allocatable :: case_path
  real(c_double) :: t_end, h, t, p
  type(c_ptr) :: c
  integer(c_int) :: s
  integer(c_size_t) :: corner, right
  type(IsphStepReport) :: rep
  type(IsphBodyLoad) :: load
  integer :: k, n

  call get_arg_string(1, "cases/dam_break_2d.toml", case_path)
  t_end = get_arg_real(2, 0.5_c_double)
  h = get_arg_real(3, 0.01_c_double)

  if (isph_abi_version() /= HEADER_ABI_VERSION) then
    write (error_unit, '(a,i0,a,i0)') "library ABI ", isph_abi_version(), &
        ", header ABI ", HEADER_ABI_VERSION
    call quit(1)
  end if

  c = c_null_ptr
  s = isph_component_new_from_file(trim(case_path)//c_null_char, c)
  if (s /= ISPH_STATUS_OK) call fail(c, "create", s)  ! the handle exists even then
  s = isph_initialize(c)
  if (s /= ISPH_STATUS_OK) call fail(c, "initialize", s)

  corner = 0
  right = 0
  s = isph_probe_index(c, "p_corner"//c_null_char, corner)
  if (s /= ISPH_STATUS_OK) call fail(c, "probe_index", s)
  s = isph_body_index(c, "tank.right"//c_null_char, right)
  if (s /= ISPH_STATUS_OK) call fail(c, "body_index", s)

  t = 0.0_c_double
  n = int(t_end / h + 0.5_c_double)
  do k = 1, n
    s = isph_do_step(c, t, h, rep)
    if (s /= ISPH_STATUS_OK) call fail(c, "do_step", s)
    s = isph_time(c, t)
    if (s /= ISPH_STATUS_OK) call fail(c, "time", s)
    p = 0.0_c_double
    s = isph_probe_value(c, corner, p)
    if (s /= ISPH_STATUS_OK) call fail(c, "probe_value", s)
    s = isph_body_load(c, right, load)
    if (s /= ISPH_STATUS_OK) call fail(c, "body_load", s)
    write (output_unit, '(a)') "t=" // real_text(t) // " p_corner=" // real_text(p) // &
        " fx_right=" // real_text(load%force(1)) // " substeps=" // int_text(rep%substeps)
  end do

  s = isph_terminate(c)
  if (s /= ISPH_STATUS_OK) call fail(c, "terminate", s)
  call isph_component_free(c)

contains

  ! Argument `i` as a string, or `default` when absent.
  subroutine get_arg_string(i, default, value)
    integer, intent(in) :: i
    character(len=*), intent(in) :: default
    character(len=:), allocatable, intent(out) :: value
    integer :: length, stat
    call get_command_argument(i, length=length, status=stat)
    if (stat /= 0 .or. length == 0) then
      value = default
      return
    end if
    allocate (character(len=length) :: value)
    call get_command_argument(i, value, status=stat)
    if (stat /= 0) then
      write (error_unit, '(a,i0)') "cannot read command-line argument ", i
      call quit(1)
    end if
  end subroutine get_arg_string

  ! Argument `i` as a real, or `default` when absent.
  function get_arg_real(i, default) result(v)
    integer, intent(in) :: i
    real(c_double), intent(in) :: default
    real(c_double) :: v
    character(len=:), allocatable :: text
    integer :: ios
    if (command_argument_count() < i) then
      v = default
      return
    end if
    call get_arg_string(i, "", text)
    read (text, *, iostat=ios) v
    if (ios /= 0) then
      write (error_unit, '(a,i0,a)') "argument ", i, " is not a number: " // text
      call quit(1)
    end if
  end function get_arg_real

  ! A real with 18 significant digits (round-trips a double), no leading blanks.
  function real_text(x) result(r)
    real(c_double), intent(in) :: x
    character(len=:), allocatable :: r
    character(len=32) :: buf
    write (buf, '(es26.17e3)') x
    r = trim(adjustl(buf))
  end function real_text

  ! An integer with no blanks. uint32_t values above 2^31 - 1 would read as negative
  ! here; sub-step counts never get there.
  function int_text(i) result(r)
    integer(c_int32_t), intent(in) :: i
    character(len=:), allocatable :: r
    character(len=16) :: buf
    write (buf, '(i0)') i
    r = trim(buf)
  end function int_text

  ! Report a failed call with the handle's last error text, free it, exit 1.
  subroutine fail(handle, what, status)
    type(c_ptr), intent(in) :: handle
    character(len=*), intent(in) :: what
    integer(c_int), intent(in) :: status
    character(kind=c_char, len=1024) :: msg
    integer(c_size_t) :: needed
    integer :: nul
    msg = c_null_char
    needed = 0
    if (c_associated(handle)) then
      if (isph_last_error(handle, msg, len(msg, kind=c_size_t), needed) /= ISPH_STATUS_OK) then
        msg = c_null_char
      end if
    end if
    nul = index(msg, c_null_char)
    if (nul == 0) nul = len(msg) + 1
    write (error_unit, '(a,i0,a)') what // " failed with status ", status, ": " // msg(1:nul - 1)
    call isph_component_free(handle)
    call quit(1)
  end subroutine fail

  ! Flush the Fortran units and exit with `code`.
  subroutine quit(code)
    integer, intent(in) :: code
    flush (output_unit)
    flush (error_unit)
    call c_exit(int(code, c_int))
  end subroutine quit

end program dam_break
