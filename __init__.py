"""mocapseg: cut motion-capture takes into low-level motion primitives (Blender extension entry point).

The checkout root is the extension package.  Blender calls ``register`` and
``unregister``; the add-on (and with it bpy and scipy) is imported only then,
so tools that merely import this file from a checkout, pytest among them,
need neither.
"""


def register() -> None:
    if __package__:
        from .mocapseg_addon import register as register_addon

        register_addon()


def unregister() -> None:
    if __package__:
        from .mocapseg_addon import unregister as unregister_addon

        unregister_addon()
