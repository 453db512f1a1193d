"""cograsp.grasping"""
