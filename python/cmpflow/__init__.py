"""cmpflow from Python: read what the C++ system writes, and run it.

Pure Python over numpy (and h5py for datasets, PyYAML for run directories):

- ``cmpflow.datasets.open(path)``: a dataset file of ``scene.BuildDataset`` (docs/datasets.md)
  as numpy arrays, format- and version-checked;
- ``cmpflow.primitives``: the RBF basis and ``primitives.Reconstruct`` in numpy;
- ``cmpflow.runs.open(run_dir)``: a run directory's manifest, resolved graph, tables and timings;
- ``cmpflow.models.load(path)``: a model exported by ``cmpflow export model`` as a
  ``torch.nn.Module`` (needs python3-torch), sampling and localizing as the C++ nodes do;
- ``cmpflow.run(graph, set={...}, threads=...)``: runs the ``cmpflow`` command line and returns
  the run directory, opened.

docs/python.md describes each; nothing here is compiled.
"""

from .errors import Error, DatasetError, ModelError, RunDirError, RunError, BinaryNotFound

__all__ = ["Error", "DatasetError", "ModelError", "RunDirError", "RunError", "BinaryNotFound",
           "run", "datasets", "models", "primitives", "runs"]
__version__ = "0.1.0"


def run(graph, set=None, threads=None, out=None, binary=None, **options):  # noqa: A002
    """Runs ``cmpflow run GRAPH`` and returns the run directory, opened (``cmpflow.runs.Run``).

    See ``cmpflow.runs.run`` for the options; imported lazily so that ``import cmpflow`` needs
    neither PyYAML nor a binary.
    """
    from . import runs
    return runs.run(graph, set=set, threads=threads, out=out, binary=binary, **options)


def __getattr__(name):
    # ``cmpflow.datasets`` etc. without an explicit import, loaded on first use (h5py is only
    # needed by the datasets module, torch by the models module).
    if name in ("datasets", "models", "primitives", "runs"):
        import importlib
        return importlib.import_module("." + name, __name__)
    raise AttributeError("module 'cmpflow' has no attribute '%s'" % name)
