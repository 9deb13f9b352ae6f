"""_lib.py - the ctypes declarations of include/cavsim.h; where the
library is found: _paths.py ($CAVSIM_LIB, the wheel's copy, the checkout's
build/libcavsim.so, the loader's path).
The library must be the release of the header these declarations follow
(VERSION_NUMBER, as CAVSIM_VERSION_NUMBER): another one is refused at
import, as sqlite3.h advises with sqlite3_libversion_number()."""
import ctypes

from . import _paths


OK, EINVAL, EPARSE, EIO, ENOMEM, EPLANT, EMISUSE, EINTR = 0, -1, -2, -3, -4, -5, -7, -8
SEED_SCENARIO = (1 << 64) - 1
VERSION, VERSION_NUMBER = "1.0", 1000000  # include/cavsim.h's CAVSIM_VERSION(_NUMBER)

STOP_FN = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p)


def _load():
    # which file: _paths.py; the SUMO shim modules are found by the library
    # beside itself (src/plant/sumo_load.c), so nothing sets the environment
    path = _paths.library_candidate()
    lib = ctypes.CDLL(path)
    try:
        number = lib.cavsim_version_number
    except AttributeError:
        raise ImportError(f"{path}: a libcavsim older than {VERSION} (no cavsim_version_number); "
                          "rebuild it (make)") from None
    number.restype, number.argtypes = ctypes.c_int, []
    if number() != VERSION_NUMBER:
        raise ImportError(f"{path}: libcavsim {number()} is not the release {VERSION_NUMBER} "
                          f"({VERSION}) this package is for; rebuild it (make) or set CAVSIM_LIB")
    c_int, c_double, c_char_p, c_void_p = ctypes.c_int, ctypes.c_double, ctypes.c_char_p, ctypes.c_void_p
    P = ctypes.POINTER
    sig = {
        "cavsim_version": (c_char_p, []),
        "cavsim_api_version": (c_int, []),
        "cavsim_version_number": (c_int, []),
        "cavsim_strerror": (c_char_p, [c_int]),
        "cavsim_open": (c_int, [c_char_p, c_char_p, P(c_char_p), c_int, P(c_void_p),
                                c_char_p, ctypes.c_size_t]),
        "cavsim_errmsg": (c_char_p, [c_void_p]),
        "cavsim_set_plant": (c_int, [c_void_p, c_char_p, P(c_char_p), c_int]),
        "cavsim_set_output_dir": (c_int, [c_void_p, c_char_p]),
        "cavsim_set_stop": (c_int, [c_void_p, STOP_FN, c_void_p, c_char_p]),
        "cavsim_reset": (c_int, [c_void_p, ctypes.c_ulonglong, c_char_p, c_char_p]),
        "cavsim_step": (c_int, [c_void_p]),
        "cavsim_run": (c_int, [c_void_p]),
        "cavsim_done": (c_int, [c_void_p]),
        "cavsim_finish": (c_int, [c_void_p]),
        "cavsim_n_cells": (c_int, [c_void_p]),
        "cavsim_n_steps": (c_int, [c_void_p]),
        "cavsim_step_index": (c_int, [c_void_p]),
        "cavsim_time_s": (c_double, [c_void_p]),
        "cavsim_tts_veh_h": (c_double, [c_void_p]),
        "cavsim_param": (c_int, [c_void_p, c_char_p, P(c_double)]),
        "cavsim_density": (c_int, [c_void_p, c_void_p, c_int]),
        "cavsim_estimate": (c_int, [c_void_p, c_void_p, c_int]),
        "cavsim_measured": (c_int, [c_void_p, c_void_p, c_int]),
        "cavsim_cav_count": (c_int, [c_void_p]),
        "cavsim_cavs": (c_int, [c_void_p] + [c_void_p] * 7 + [c_int]),
        "cavsim_cav_type_name": (c_char_p, [c_int]),
        "cavsim_set_local_view": (c_int, [c_void_p, c_int]),
        "cavsim_cav_gaps": (c_int, [c_void_p, c_void_p, c_void_p, c_int]),
        "cavsim_emissions": (c_int, [c_void_p, P(c_double), P(c_double)]),
        "cavsim_draw_cavs": (c_int, [c_void_p, c_void_p, c_void_p, c_int]),
        "cavsim_wave_count": (c_int, [c_void_p]),
        "cavsim_waves": (c_int, [c_void_p] + [c_void_p] * 7 + [c_int]),
        "cavsim_command": (c_int, [c_void_p, c_int, c_void_p, c_void_p]),
        "cavsim_result_count": (c_int, []),
        "cavsim_result_name": (c_char_p, [c_int]),
        "cavsim_result_index": (c_int, [c_char_p]),
        "cavsim_result_text": (c_int, [c_void_p, c_int, c_char_p, ctypes.c_size_t]),
        "cavsim_result_value": (c_int, [c_void_p, c_int, P(c_double)]),
        "cavsim_close": (None, [P(c_void_p)]),
        "cavsim_load_plugin": (c_int, [c_char_p, c_char_p, ctypes.c_size_t]),
    }
    for name, (res, args) in sig.items():
        f = getattr(lib, name)
        f.restype, f.argtypes = res, args
    return lib


lib = _load()
LIB_FILE = _paths.loaded_file(lib.cavsim_version)  # the file the loader took (real path)
DATA = _paths.data_dirs(LIB_FILE)  # its scenarios/ and sumo/ (_paths.py)
