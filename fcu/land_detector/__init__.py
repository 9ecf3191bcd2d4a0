"""land_detector"""
