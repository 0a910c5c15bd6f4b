"""The costbt_interfaces colcon package, also shipped as costbt's package data.

ROS 2 users build this folder with colcon (``rosidl_generate_interfaces``); costbt reads the same
``msg/*.msg`` and ``action/*.action`` files at run time through ``importlib.resources``, so the two
sides share one definition. This module holds no code.
"""
