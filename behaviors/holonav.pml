<?xml version="1.0" encoding="UTF-8" ?>
<Package name="holonav" format_version="4">
    <Manifest src="../manifest.xml" />
    <BehaviorDescriptions>
        <BehaviorDescription name="behavior" src="calibrate-head" xar="behavior.xar" />
        <BehaviorDescription name="behavior" src="calibrate-base" xar="behavior.xar" />
        <BehaviorDescription name="behavior" src="navigate" xar="behavior.xar" />
    </BehaviorDescriptions>
    <Dialogs />
    <Resources>
        <File name="holonav_box" src="lib/holonav_box.py" />
    </Resources>
    <Topics />
    <IgnoredPaths />
</Package>
