"""The root of a beam_env checkout: not a package (the package is ``beam_env/`` inside it).

A checkout is often a folder named ``beam_env``. Python run from the folder above it puts that folder
first on ``sys.path``, so ``import beam_env`` would find the checkout before the installed package:
without this file, an empty namespace package, and ``gym.make("beam_env/...")`` would fail with
``NamespaceNotFound``. With it, that import gives the package inside the checkout
(``<checkout>/beam_env/``, the code you are looking at), registered as usual. Imported under any
other name, it does nothing.
"""

import os as _os

if __name__ == "beam_env":  # the checkout imported as the package: load the package inside it
    __path__[:] = [_os.path.join(_os.path.dirname(_os.path.abspath(__file__)), "beam_env")]  # noqa: F821
    __file__ = _os.path.join(__path__[0], "__init__.py")  # noqa: F821
    with open(__file__, encoding="utf-8") as _source:
        exec(compile(_source.read(), __file__, "exec"))  # noqa: S102 - the package's own __init__
