"""Package data read with :mod:`importlib.resources`: the shipped scenarios (``scenarios/*.yaml``) and a
MotionBenchMaker sample (``motionbenchmaker/``). :mod:`tamp_cli.shipped` is the way to reach them."""
