# The labelled segments of a demonstration (/demo/segments); header.stamp = recording start.
std_msgs/Header header
imitate_msgs/Segment[] segments
