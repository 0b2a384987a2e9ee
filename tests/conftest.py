import os
import tempfile

# Keep generated networks out of the user's cache and shared across this session's tests.
os.environ.setdefault("TMARL_CACHE", os.path.join(tempfile.gettempdir(), "tmarl-test-cache"))
