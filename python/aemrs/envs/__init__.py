"""Layer 7, environments for other controllers: Gymnasium's ``aemrs/Explore-v0``.

Importing this package registers ``aemrs/Explore-v0`` (needs ``pip install 'aemrs[gym]'``);
the environments live in :mod:`aemrs.envs.explore` (see docs/gym.md). Imports only
``aemrs.sim``; nothing in aemrs imports it.
"""

from aemrs.envs.explore import ENV_ID, ExploreEnv, ExploreVectorEnv, render_frame, resolve_room

__all__ = ["ENV_ID", "ExploreEnv", "ExploreVectorEnv", "render_frame", "resolve_room"]
