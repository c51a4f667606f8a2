from .flownet import *  # noqa: F401,F403
from .vomodel import *  # noqa: F401,F403
