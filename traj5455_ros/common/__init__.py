"""Generic pieces several layers share without reaching into each other: the node parameter
schema and the joint-name checks."""
