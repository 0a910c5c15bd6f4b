"""The worker's web page: an ASGI app that runs a tree and serves live costs, plan, tree and claim buttons."""
