"""One module per ``imitate`` command, each defining ``command`` (a click.Command).

A command only turns options into a parameter dict and calls the stage through
:func:`pipeline.steps.run_step`; the work lives in the stage.
"""
