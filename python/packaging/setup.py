# The package holds compiled modules that setuptools does not build: say so, so that the wheel is
# tagged for this interpreter and platform (not py3-none-any) and installs into platlib.
from setuptools import setup
from setuptools.dist import Distribution


class BinaryDistribution(Distribution):
    def has_ext_modules(self):
        return True


setup(distclass=BinaryDistribution)
