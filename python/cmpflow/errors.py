"""The exceptions of the cmpflow package: each message names the file (or command) and what is
wrong, as the C++ system's errors do."""


class Error(Exception):
    """Base of every error the cmpflow package raises."""


class DatasetError(Error):
    """A dataset file is missing, not HDF5, not a cmpflow dataset, of another format version, or
    lacks a split or an array (or has one of the wrong shape)."""


class ModelError(Error):
    """A model export (``cmpflow export model``) is missing, truncated, of another format or
    version, or holds tensors its config does not imply."""


class RunDirError(Error):
    """A run directory is missing, or a file of it is missing or unreadable."""


class BinaryNotFound(Error):
    """No cmpflow command-line binary was found (the message lists where it was looked for)."""


class RunError(Error):
    """``cmpflow run`` exited with a non-zero status; ``returncode``, ``stderr``, ``stdout`` and
    ``command`` say how and why; ``run_dir`` is the directory of a run that started (its
    manifest records the failure), else None."""

    def __init__(self, command, returncode, stdout, stderr, run_dir=None):
        self.command = list(command)
        self.returncode = returncode
        self.stdout = stdout
        self.stderr = stderr
        self.run_dir = run_dir
        if returncode is None:
            what = "it did not finish"
        else:
            what = {1: "the run failed", 2: "bad usage or an invalid graph"}.get(
                returncode, "it exited with status %s" % returncode)
        tail = stderr.strip() or stdout.strip() or "(no output)"
        super().__init__("%s: %s (exit %s):\n%s" % (" ".join(self.command), what, returncode,
                                                    tail))
