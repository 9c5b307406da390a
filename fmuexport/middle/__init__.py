"""The middle of the compiler: the flat model arranged into a computation (causalization, state
selection) and read into the :class:`~fmuexport.middle.model.Model` the back end generates code for."""
