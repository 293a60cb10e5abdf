"""dva from Python: problems, analyses, frequency responses and optimisations
through the shared libdva (ctypes; numpy for arrays).

    import dva, numpy
    p = dva.Problem.load("problems/gebai2016-dual.cfg")
    p.set("absorbers.absorber1.pendulum.beta", 0.002)
    r = p.analyze()                  # the dict of `dva analyze --json`
    f, resp = p.frf(numpy.linspace(1, 15, 500))
    best = p.optimize(threads=2)     # the content of optimum.json

In the dicts, as in dva's JSON, an infinite figure (the life of a beam at
or below its endurance limit, the factor of an unstressed one) is the
string "infinite" and None means "not applicable" (a pendulum-form
absorber's stresses, a life without an S-N line); dva.real() turns a
value into a float (inf, or nan for None).

Every call goes through libdva's public C API, the one the dva command
uses, so the numbers are the command's. The library is found through
DVA_LIBRARY (a path to libdva.so) when set, else the installed one
(libdva.so.0), else a developer's build tree (build/libdva.so beside
python/).
"""
import ctypes
import ctypes.util
import json
import numbers
import os

import numpy

__all__ = ["Problem", "real", "Error", "InputError", "ComputeError", "NoMemoryError",
           "FileError", "library_path"]

def real(value):
    """A JSON figure of dva as a float: "infinite" and "-infinite" (dva's
    spelling of infinite values) become +-inf, None ("not applicable")
    becomes nan, numbers stay as they are."""
    if value is None:
        return float("nan")
    if value in ("infinite", "-infinite"):
        return float(value[:-len("infinite")] + "inf")
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return float(value)
    raise TypeError("expected a dva JSON number, \"infinite\" or None, "
                    "found %r" % (value,))


# dva_status (include/dva/context.h)
_OK, _ECOMPUTE, _EINPUT, _ENOMEM, _EIO = 0, 1, 2, 3, 4
_MSG_MAX = 1024  # DVA_MSG_MAX
# dva_optimise_best writes r->n_con <= DVA_MAX_CONSTRAINTS (8 per absorber
# + 1) values: an over-sized buffer keeps this module independent of it.
_CONSTRAINTS_BUF = 4096
# dva_eval_solve's outputs: n_arm and n_arm + n_abs complex values; the
# buffers are sized from the problem, with room to spare.
_DOF_SPARE = 8


class Error(Exception):
    """A dva failure: status (dva_status) and dva's message."""

    def __init__(self, message, status):
        super().__init__(message)
        self.message = message
        self.status = status


class InputError(Error):
    """Bad input: a problem file, a --set value (the CLI's exit status 2)."""


class ComputeError(Error):
    """A computation failed (singular system, solver error; exit status 1)."""


class NoMemoryError(Error, MemoryError):
    """libdva ran out of memory."""


class FileError(Error, OSError):
    """A file could not be read or written."""


_ERRORS = {_EINPUT: InputError, _ECOMPUTE: ComputeError,
           _ENOMEM: NoMemoryError, _EIO: FileError}


class _Ctx(ctypes.Structure):  # dva_ctx: plain data (context.h)
    _fields_ = [("status", ctypes.c_int), ("msg", ctypes.c_char * _MSG_MAX)]


class _Override(ctypes.Structure):  # dva_override (problem.h)
    _fields_ = [("key", ctypes.c_char_p), ("value", ctypes.c_char_p)]


class _OptOptions(ctypes.Structure):  # dva_opt_options (optimise.h)
    _fields_ = [("threads", ctypes.c_int), ("n_warm", ctypes.c_int),
                ("warm", ctypes.POINTER(ctypes.c_double)),
                ("progress", ctypes.c_void_p),
                ("progress_arg", ctypes.c_void_p)]


def _candidates():
    env = os.environ.get("DVA_LIBRARY")
    if env:
        return [env]  # asked for explicitly: no fallback hides a bad path
    found = ctypes.util.find_library("dva")
    here = os.path.dirname(os.path.abspath(__file__))
    build = os.path.join(here, os.pardir, os.pardir, "build", "libdva.so")
    return [c for c in (found, "libdva.so.0", os.path.normpath(build)) if c]


def _open():
    tried = []
    for c in _candidates():
        try:
            return ctypes.CDLL(c), c
        except OSError as e:
            tried.append("%s (%s)" % (c, e))
    raise ImportError("dva: cannot load libdva; tried " + "; ".join(tried)
                      + ". Set DVA_LIBRARY to the path of libdva.so.")


_lib, library_path = _open()
_libc = ctypes.CDLL(None)  # free() for the text libdva returns

_P, _S = ctypes.c_void_p, ctypes.c_int
_CTX = ctypes.POINTER(_Ctx)


def _proto(name, restype, *argtypes):
    f = getattr(_lib, name)
    f.restype, f.argtypes = restype, list(argtypes)
    return f


_problem_create = _proto("dva_problem_create", _P)
_problem_destroy = _proto("dva_problem_destroy", None, _P)
_problem_load_with = _proto("dva_problem_load_with", _S, ctypes.c_char_p,
                            ctypes.POINTER(_Override), ctypes.c_int, _P, _CTX)
_problem_joint = _proto("dva_problem_joint", ctypes.c_int, _P, ctypes.c_char_p)
_problem_unit_inputs = _proto("dva_problem_unit_inputs", None, _P, _P)
_problem_evaluator = _proto("dva_problem_evaluator", _P, _P, _CTX)
_eval_destroy = _proto("dva_eval_destroy", None, _P)
_eval_solve = _proto("dva_eval_solve", _S, _P, ctypes.c_double, _P, _P, _P,
                     _CTX)
_analysis_create = _proto("dva_analysis_create", _P)
_analysis_destroy = _proto("dva_analysis_destroy", None, _P)
_analysis_run = _proto("dva_analysis_run", _S, _P, _P, _CTX)
_analysis_string = _proto("dva_report_analysis_string", _P, _P, _P)
_opt_result_create = _proto("dva_opt_result_create", _P)
_opt_result_destroy = _proto("dva_opt_result_destroy", None, _P)
_optimise_run = _proto("dva_optimise_run", _S, _P, ctypes.POINTER(_OptOptions),
                       _P, _CTX)
_optimise_best = _proto("dva_optimise_best", _S, _P, _P, _P, _P,
                        ctypes.POINTER(ctypes.c_double), _CTX)
_optimise_free = _proto("dva_optimise_free", _S, _P, _P, _CTX)
_optimum_string = _proto("dva_report_optimum_string", _P, _P, _P, _P, _P,
                         ctypes.POINTER(ctypes.c_double))
_libc.free.restype, _libc.free.argtypes = None, [_P]


def _check(status, ctx):
    if status != _OK:
        cls = _ERRORS.get(status, Error)
        raise cls(ctx.msg.decode("utf-8", "replace"), status)


def _json(text_ptr):
    """json.loads of a text libdva allocated, which is then freed."""
    if not text_ptr:
        raise NoMemoryError("out of memory", _ENOMEM)
    try:
        return json.loads(ctypes.string_at(text_ptr).decode("utf-8"))
    finally:
        _libc.free(text_ptr)


def _value_text(value):
    """A --set value: floats as the shortest text that reads back exactly."""
    if isinstance(value, bool):
        raise TypeError("dva: a value is a number or a string, not a bool")
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):  # numpy's floats too
        return repr(float(value))
    return str(value)


class _Owned:
    """A heap object from a dva_*_create, freed by its dva_*_destroy."""

    def __init__(self, create, destroy):
        self.ptr = create()
        self._destroy = destroy
        if not self.ptr:
            raise NoMemoryError("out of memory", _ENOMEM)

    def __enter__(self):
        return self.ptr

    def __exit__(self, *exc):
        self._destroy(self.ptr)
        self.ptr = None


class Problem:
    """A problem file loaded by libdva, with --set style overrides."""

    def __init__(self, path, overrides=()):
        """path: the problem file (relative to the working directory at each
        reload); overrides: {KEY: value} as given to set()."""
        self.path = os.fspath(path)
        self._overrides = dict(overrides)
        self._ptr = _problem_create()
        if not self._ptr:
            raise NoMemoryError("out of memory", _ENOMEM)
        self._load(self._overrides)

    @classmethod
    def load(cls, path, **kwargs):
        """Load and validate the problem file at path (InputError if bad)."""
        return cls(path, **kwargs)

    def __del__(self):
        if getattr(self, "_ptr", None):
            _problem_destroy(self._ptr)
            self._ptr = None

    def _load(self, overrides):
        keep = [(k.encode(), _value_text(v).encode())
                for k, v in overrides.items()]
        arr = (_Override * max(1, len(keep)))(*[_Override(k, v) for k, v in keep])
        ctx = _Ctx()
        _check(_problem_load_with(self.path.encode(), arr, len(keep),
                                  self._ptr, ctypes.byref(ctx)), ctx)

    @property
    def overrides(self):
        """The overrides applied, KEY: value, in the order first set."""
        return dict(self._overrides)

    def set(self, key, value):
        """Override KEY (a dotted path, as `dva analyze --set KEY=VALUE`) and
        reload; a bad key or value raises InputError and changes nothing."""
        trial = dict(self._overrides)
        trial[key] = value
        try:
            self._load(trial)
        except Error:
            self._load(self._overrides)
            raise
        self._overrides = trial
        return self

    def analyze(self):
        """The analysis as the dict of `dva analyze --json`."""
        with _Owned(_analysis_create, _analysis_destroy) as a:
            ctx = _Ctx()
            _check(_analysis_run(self._ptr, a, ctypes.byref(ctx)), ctx)
            return _json(_analysis_string(self._ptr, a))

    def frf(self, freq_hz, inputs=None):
        """Frequency response to unit in-phase moments at the input joints
        (default: every excited joint), as `dva frf`: returns (freq_hz,
        {column: array}) with the CSV's columns in degrees per N m:
        <joint>_arm_deg, <joint>_controlled_deg, <absorber>_deg."""
        f = numpy.asarray(freq_hz, dtype=float).ravel()
        doc = self.analyze()
        joints = [j["name"] for j in doc["joints"]]
        absorbers = [a["name"] for a in doc["absorbers"]]
        n, na = len(joints), len(absorbers)
        F = numpy.zeros(n + _DOF_SPARE, dtype=complex)
        if inputs is None:
            _problem_unit_inputs(self._ptr, F.ctypes.data)
        else:
            for name in inputs:
                j = _problem_joint(self._ptr, name.encode())
                if j < 0:
                    raise InputError('no joint "%s" in %s' % (name, self.path),
                                     _EINPUT)
                F[j] = 1.0
        x0 = numpy.zeros(n + _DOF_SPARE, dtype=complex)
        x = numpy.zeros(n + na + _DOF_SPARE, dtype=complex)
        amp0 = numpy.empty((f.size, n))
        amp = numpy.empty((f.size, n + na))
        ctx = _Ctx()
        ev = _problem_evaluator(self._ptr, ctypes.byref(ctx))
        if not ev:
            _check(ctx.status or _ECOMPUTE, ctx)
        try:
            for k, fk in enumerate(f):
                _check(_eval_solve(ev, 2 * numpy.pi * fk, F.ctypes.data,
                                   x0.ctypes.data, x.ctypes.data,
                                   ctypes.byref(ctx)), ctx)
                amp0[k] = numpy.abs(x0[:n])
                amp[k] = numpy.abs(x[:n + na])
        finally:
            _eval_destroy(ev)
        deg = numpy.degrees
        out = {}
        for j, name in enumerate(joints):
            out[name + "_arm_deg"] = deg(amp0[:, j])
            out[name + "_controlled_deg"] = deg(amp[:, j])
        for i, name in enumerate(absorbers):
            out[name + "_deg"] = deg(amp[:, n + i])
        return f, out

    def optimize(self, threads=0):
        """Optimise the design variables of the optimize block, as `dva
        optimize` (threads 0: all cores); returns the content of
        optimum.json. A run with no feasible design is not an error here:
        the dict says "feasible": false."""
        opts = _OptOptions(threads=int(threads or 0))
        c = (ctypes.c_double * _CONSTRAINTS_BUF)()
        with _Owned(_opt_result_create, _opt_result_destroy) as r, \
                _Owned(_problem_create, _problem_destroy) as bp, \
                _Owned(_analysis_create, _analysis_destroy) as an:
            ctx = _Ctx()
            _check(_optimise_run(self._ptr, ctypes.byref(opts), r,
                                 ctypes.byref(ctx)), ctx)
            _check(_optimise_free(self._ptr, r, ctypes.byref(ctx)), ctx)
            _check(_optimise_best(self._ptr, r, bp, an, c, ctypes.byref(ctx)),
                   ctx)
            return _json(_optimum_string(self._ptr, r, bp, an, c))
