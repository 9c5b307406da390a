"""The front end: a class of a loaded library, looked up, instantiated and flattened into a
:class:`~fmuexport.flat.FlatClass`."""
