"""Entry module of the online monitor node (console script `manipulability_monitor`).

The node itself lives in `uwarm_manip.ros.node`; this module keeps the documented import path
`uwarm_manip.node.ManipulabilityMonitor` and the console-script target `uwarm_manip.node:main`."""
import sys

from .ros.node import ManipulabilityMonitor, main

__all__ = ['ManipulabilityMonitor', 'main']

if __name__ == '__main__':
    sys.exit(main())
